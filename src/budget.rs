//! How much a study or an audit may spend. Its own module, so that the audit, the
//! studies and the sharded jobs (which name the budget of the job a part belongs
//! to) can all use it without depending on one another.

/// How much to spend: `quick` for a look (minutes on 2 cores), `full` for the
/// committed reports (for the audit: the cap on its stages, `audit::stages`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Budget {
    Quick,
    Full,
}

impl Budget {
    pub fn name(self) -> &'static str {
        match self {
            Budget::Quick => "quick",
            Budget::Full => "full",
        }
    }
}
