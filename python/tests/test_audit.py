"""The claims audit from Python: a subset (claims 4 and 5, quick budget), judged
exactly as ``granular audit --json`` judges it."""

import json

import pytest

import granular


def strip_times(node):
    """The audit's JSON without what a second run changes: wall times (of runs,
    stages and verdicts) and the figures (the command line writes them, the
    package does not)."""
    if isinstance(node, dict):
        return {k: strip_times(v) for k, v in node.items() if k not in ("wall_seconds", "seconds", "decided_after_seconds", "figures")}
    if isinstance(node, list):
        return [strip_times(v) for v in node]
    return node


@pytest.fixture(scope="module")
def subset():
    return granular.audit(only=[4, "departure-below-0-6"], threads=2, progress=False)


def test_the_subset_is_judged_as_the_cli_judges_it(cli, subset, tmp_path):
    out = cli("audit", "--only", "4", "--only", "departure-below-0-6", "--threads", "2", "--json", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    expected = json.loads(out.stdout)
    assert strip_times(subset.json) == strip_times(expected)
    for ours, theirs in zip(subset.claims, expected["claims"]):
        print(f"claim {ours.claim} {ours.id}: {ours.measured} ± {ours.stderr} {ours.criterion}: {ours.verdict}")
        assert (ours.id, ours.verdict, ours.measured, ours.stderr) == (theirs["id"], theirs["verdict"], theirs["measured"], theirs["stderr"])
        assert [(r.name, r.verdict, r.measured) for r in ours.readings] == [(r["name"], r["verdict"], r["measured"]) for r in theirs["readings"]]


def test_claims_readings_and_checks_are_typed(subset):
    assert subset.budget == "quick" and [c.claim for c in subset.claims] == [4, 5]
    rods = subset["rods-underpopulated"]
    assert rods.verdict in ("supported", "contradicted", "inconclusive")
    assert rods.readings and all(isinstance(r, granular.Reading) for r in rods.readings)
    assert all(1 <= k <= len(rods.json["checks"]) for r in rods.readings for k in r.checks)
    assert rods.measured is not None and rods.stderr is not None and rods.stderr > 0
    assert "rods-underpopulated" in subset.table() and json.loads(subset.to_json()) == subset.json
    with pytest.raises(KeyError):
        subset["no-such-claim"]
