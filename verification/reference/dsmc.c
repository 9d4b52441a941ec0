/*
 * dsmc.c -- independent minimal reference DSMC for the homogeneous mean-field
 * inelastic Boltzmann equation (smooth hard spheres, constant restitution).
 *
 * Scheme: event-driven DSMC, variant (b) of PHYSICS.md section 3:
 *   candidates at total rate Lambda = (N/2) * n sigma^(d-1) * S_d * gmax,
 *   (n sigma^(d-1) = 1), exponential waiting times, uniform pair i != j,
 *   impact direction s uniform on the unit sphere (1D: s = +-1),
 *   acceptance (g.s)^+ / gmax.
 *   gmax = 2 max_i |v_i - V0| (strict majorant) recomputed from all particles
 *   (brought up to date) at the start of every chunk of N/2 accepted collisions,
 *   raised immediately whenever an updated / post-collision velocity exceeds it.
 * Forcing: none, or white noise of strength D, integrated lazily (exact
 *   Gaussian increments of variance 2 D dt per component since last update).
 *
 * Usage: dsmc key=value ...   (see defaults in main)
 *   d=2 N=10000 alpha=0.8 D=1 (D=0 -> free cooling) T0=1 warm=20 samp=100
 *   snap=0.5 (collisions/particle between snapshots; 0 = no snapshots)
 *   seed=1 safety=1.0 (gmax multiplier, 1 = strict 2 max|v-V0|)
 *   ts=<file> (time series: t ncoll/N*2 T a2)  timed=1 (time-grid snapshots for
 *   forced runs, spacing = snap / nu estimated at end of warm-up)
 *
 * Output: one summary line "RUN key=value ..." on stdout.
 */
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <math.h>
#include <time.h>

/* ---------------- RNG: xoshiro256** seeded by splitmix64 ---------------- */
static uint64_t rs[4];
static inline uint64_t rotl(const uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
static inline uint64_t next_u64(void) {
    const uint64_t result = rotl(rs[1] * 5, 7) * 9;
    const uint64_t t = rs[1] << 17;
    rs[2] ^= rs[0]; rs[3] ^= rs[1]; rs[1] ^= rs[2]; rs[0] ^= rs[3];
    rs[2] ^= t; rs[3] = rotl(rs[3], 45);
    return result;
}
static uint64_t splitmix64(uint64_t *x) {
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static void seed_rng(uint64_t seed) {
    uint64_t x = seed;
    for (int k = 0; k < 4; k++) rs[k] = splitmix64(&x);
}
/* uniform in [0,1) */
static inline double unif(void) { return (next_u64() >> 11) * 0x1.0p-53; }
/* uniform integer in [0,n) */
static inline uint64_t unif_int(uint64_t n) {
    return (uint64_t)(((unsigned __int128)next_u64() * n) >> 64);
}
/* standard normal, Marsaglia polar with cache */
static int g_have = 0;
static double g_saved;
static inline double gauss(void) {
    if (g_have) { g_have = 0; return g_saved; }
    double x, y, r2;
    do {
        x = 2.0 * unif() - 1.0;
        y = 2.0 * unif() - 1.0;
        r2 = x * x + y * y;
    } while (r2 >= 1.0 || r2 == 0.0);
    double f = sqrt(-2.0 * log(r2) / r2);
    g_saved = y * f; g_have = 1;
    return x * f;
}
/* exponential with mean 1 */
static inline double expo(void) { return -log(1.0 - unif()); }

/* ---------------- parameters & state ---------------- */
static int d = 2;
static long N = 10000;
static double alpha = 0.8, Dn = 1.0, T0 = 1.0, warm = 20, samp = 100, snapcpp = 0.5;
static double safety = 1.0;
static uint64_t seed = 1;
static const char *tsfile = NULL;
static int timed = 0;

static double *v;      /* N*d velocities */
static double *tl;     /* time of last noise update */
static double tnow = 0.0;
static double gmax, Lambda, V0[3];
static long n_viol = 0, n_raise_coll = 0;
static double Sd;

static double now_sec(void) {
    struct timespec ts; clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static inline void set_lambda(void) { Lambda = 0.5 * (double)N * Sd * gmax; }

/* bring particle k up to time tnow; returns nothing */
static inline void noise_update(long k) {
    double dt = tnow - tl[k];
    if (dt > 0.0) {
        double sd = sqrt(2.0 * Dn * dt);
        double *vk = v + k * d;
        for (int c = 0; c < d; c++) vk[c] += sd * gauss();
    }
    tl[k] = tnow;
}
/* |v_k - V0|^2 */
static inline double dev2(long k) {
    double *vk = v + k * d, s = 0.0;
    for (int c = 0; c < d; c++) { double u = vk[c] - V0[c]; s += u * u; }
    return s;
}
/* check majorant; raise if violated. returns 1 if raised */
static inline int check_raise(long k) {
    double r2 = dev2(k);
    double h = 0.5 * gmax;
    if (r2 > h * h) {
        gmax = 2.0 * sqrt(r2) * 1.0001;
        set_lambda();
        return 1;
    }
    return 0;
}
static void update_all(void) {
    if (Dn > 0.0) for (long k = 0; k < N; k++) noise_update(k);
}
/* bring everybody up to date and keep the majorant valid (counts violations) */
static void update_all_checked(void) {
    if (Dn > 0.0) for (long k = 0; k < N; k++) { noise_update(k); n_viol += check_raise(k); }
}
static void recompute_gmax(void) {
    update_all();
    for (int c = 0; c < d; c++) V0[c] = 0.0;
    for (long k = 0; k < N; k++) for (int c = 0; c < d; c++) V0[c] += v[k * d + c];
    for (int c = 0; c < d; c++) V0[c] /= (double)N;
    double m2 = 0.0;
    for (long k = 0; k < N; k++) { double r2 = dev2(k); if (r2 > m2) m2 = r2; }
    gmax = 2.0 * sqrt(m2) * safety;
    set_lambda();
}
/* measure in CoM frame (all particles must be up to date) */
static void measure(double *T, double *a2) {
    double V[3] = {0, 0, 0};
    for (long k = 0; k < N; k++) for (int c = 0; c < d; c++) V[c] += v[k * d + c];
    for (int c = 0; c < d; c++) V[c] /= (double)N;
    double s2 = 0.0, s4 = 0.0;
    for (long k = 0; k < N; k++) {
        double u2 = 0.0;
        for (int c = 0; c < d; c++) { double u = v[k * d + c] - V[c]; u2 += u * u; }
        s2 += u2; s4 += u2 * u2;
    }
    s2 /= (double)N; s4 /= (double)N;
    *T = s2 / d;
    *a2 = ((double)d / (d + 2.0)) * s4 / (s2 * s2) - 1.0;
}

int main(int argc, char **argv) {
    for (int a = 1; a < argc; a++) {
        char *eq = strchr(argv[a], '=');
        if (!eq) { fprintf(stderr, "bad arg %s\n", argv[a]); return 1; }
        *eq = 0; const char *k = argv[a], *val = eq + 1;
        if (!strcmp(k, "d")) d = atoi(val);
        else if (!strcmp(k, "N")) N = atol(val);
        else if (!strcmp(k, "alpha")) alpha = atof(val);
        else if (!strcmp(k, "D")) Dn = atof(val);
        else if (!strcmp(k, "T0")) T0 = atof(val);
        else if (!strcmp(k, "warm")) warm = atof(val);
        else if (!strcmp(k, "samp")) samp = atof(val);
        else if (!strcmp(k, "snap")) snapcpp = atof(val);
        else if (!strcmp(k, "seed")) seed = strtoull(val, NULL, 10);
        else if (!strcmp(k, "safety")) safety = atof(val);
        else if (!strcmp(k, "ts")) tsfile = val;
        else if (!strcmp(k, "timed")) timed = atoi(val);
        else { fprintf(stderr, "unknown key %s\n", k); return 1; }
    }
    if (d < 1 || d > 3 || N < 2) { fprintf(stderr, "bad d or N\n"); return 1; }
    Sd = (d == 1) ? 2.0 : (d == 2) ? 2.0 * M_PI : 4.0 * M_PI;
    /* Maxwellian collision-frequency prefactor K_d: nu = K_d sqrt(T) */
    double Kd = 2.0 * pow(M_PI, 0.5 * (d - 1)) / tgamma(0.5 * d);
    seed_rng(seed);
    v = malloc(sizeof(double) * N * d);
    tl = malloc(sizeof(double) * N);
    /* initial Maxwellian, CoM removed */
    {
        double V[3] = {0, 0, 0}, sT = sqrt(T0);
        for (long k = 0; k < N; k++) for (int c = 0; c < d; c++) { v[k * d + c] = sT * gauss(); V[c] += v[k * d + c]; }
        for (int c = 0; c < d; c++) V[c] /= (double)N;
        for (long k = 0; k < N; k++) { for (int c = 0; c < d; c++) v[k * d + c] -= V[c]; tl[k] = 0.0; }
    }
    FILE *ts = tsfile ? fopen(tsfile, "w") : NULL;
    if (ts) fprintf(ts, "# t cpp T a2\n");

    const long chunk = N / 2;                       /* accepted collisions per gmax recomputation */
    const long nwarm = (long)llround(warm * N / 2.0);
    const long ntot = nwarm + (long)llround(samp * N / 2.0);
    const long snapevery = snapcpp > 0 ? (long)llround(snapcpp * N / 2.0) : 0;
    const double eta = 0.5 * (1.0 + alpha);
    const double dissfac = 0.25 * (1.0 - alpha * alpha);

    long nacc = 0, ncand = 0, nacc_chunk = 0;
    /* sampling accumulators */
    long nsnap = 0;
    double sumT = 0, suma2 = 0, sumT2 = 0;
    double Ediss = 0.0;                    /* energy dissipated during sampling */
    double t_start_samp = -1.0;
    long nacc_start_samp = 0;
    /* for collision frequency ratio and Haff slope */
    double prevT = -1, prevt = 0; long prevn = 0;
    double sum_nuratio = 0; long n_nuratio = 0;
    double Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;  /* LSQ of T^-1/2 vs t */
    double tsnap_dt = 0, tsnap_next = 1e300;
    int sampling = 0;

    /* start of the sampling window: reference snapshot for intervals */
#define START_SAMPLING() do { \
        sampling = 1; t_start_samp = tnow; nacc_start_samp = nacc; \
        t_loop_samp = now_sec(); \
        update_all_checked(); \
        double T_, a2_; measure(&T_, &a2_); \
        prevT = T_; prevt = tnow; prevn = nacc; \
        if (timed && snapevery > 0) { \
            /* spacing snap cpp at the collision frequency estimated from warm-up */ \
            double nu_est = (nacc > 0) ? 2.0 * nacc / (double)N / tnow : Kd * sqrt(T0); \
            tsnap_dt = snapcpp / nu_est; \
            tsnap_next = tnow + tsnap_dt; \
        } \
    } while (0)

    recompute_gmax();
    double tw0 = now_sec(), t_loop_samp = 0;
    if (nwarm == 0) START_SAMPLING();
    while (nacc < ntot) {
        double dt = expo() / Lambda;
        if (timed && sampling && tnow + dt > tsnap_next) {
            /* time-grid snapshot: memoryless, so redraw the waiting time afterwards */
            tnow = tsnap_next;
            update_all_checked();
            double T, a2; measure(&T, &a2);
            nsnap++; sumT += T; sumT2 += T * T; suma2 += a2;
            if (ts) fprintf(ts, "%.10g %.10g %.10g %.10g\n", tnow, 2.0 * nacc / (double)N, T, a2);
            if (prevT > 0) {
                double s0 = sqrt(prevT), s1 = sqrt(T), sbar = s0;
                if (fabs(s0 - s1) > 1e-12 * s0) sbar = s0 * s1 * log(s0 / s1) / (s0 - s1);
                double nu = 2.0 * (nacc - prevn) / (double)N / (tnow - prevt);
                sum_nuratio += nu / (Kd * sbar); n_nuratio++;
            }
            prevT = T; prevt = tnow; prevn = nacc;
            tsnap_next += tsnap_dt;
            continue;
        }
        tnow += dt;
        ncand++;
        long i = (long)unif_int(N);
        long j = (long)unif_int(N - 1); if (j >= i) j++;
        double s[3];
        if (d == 1) s[0] = (next_u64() >> 63) ? 1.0 : -1.0;
        else if (d == 2) { double th = 2.0 * M_PI * unif(); s[0] = cos(th); s[1] = sin(th); }
        else {
            double z = 2.0 * unif() - 1.0, ph = 2.0 * M_PI * unif(), r = sqrt(1.0 - z * z);
            s[0] = r * cos(ph); s[1] = r * sin(ph); s[2] = z;
        }
        if (Dn > 0.0) {
            noise_update(i); noise_update(j);
            n_viol += check_raise(i);
            n_viol += check_raise(j);
        }
        double *vi = v + i * d, *vj = v + j * d;
        double gs = 0.0;
        for (int c = 0; c < d; c++) gs += (vi[c] - vj[c]) * s[c];
        if (gs <= 0.0 || unif() * gmax >= gs) continue;
        /* accepted collision */
        double dv = eta * gs;
        for (int c = 0; c < d; c++) { vi[c] -= dv * s[c]; vj[c] += dv * s[c]; }
        if (sampling) Ediss += dissfac * gs * gs;
        n_raise_coll += check_raise(i);
        n_raise_coll += check_raise(j);
        nacc++; nacc_chunk++;
        if (nacc == nwarm) START_SAMPLING();
        if (!timed && sampling && snapevery > 0 && nacc > nwarm && (nacc - nwarm) % snapevery == 0) {
            update_all_checked();
            double T, a2; measure(&T, &a2);
            nsnap++; sumT += T; sumT2 += T * T; suma2 += a2;
            if (ts) fprintf(ts, "%.10g %.10g %.10g %.10g\n", tnow, 2.0 * nacc / (double)N, T, a2);
            double y = 1.0 / sqrt(T);
            Sx += tnow; Sy += y; Sxx += tnow * tnow; Sxy += tnow * y;
            double s0 = sqrt(prevT), s1 = sqrt(T), sbar = s0;
            if (fabs(s0 - s1) > 1e-12 * s0) sbar = s0 * s1 * log(s0 / s1) / (s0 - s1);
            double nu = 2.0 * (nacc - prevn) / (double)N / (tnow - prevt);
            sum_nuratio += nu / (Kd * sbar); n_nuratio++;
            prevT = T; prevt = tnow; prevn = nacc;
        }
        if (nacc_chunk >= chunk) { nacc_chunk = 0; recompute_gmax(); }
    }
    double tw1 = now_sec();
    double wall = tw1 - tw0;
    double wall_samp = sampling ? tw1 - t_loop_samp : 0;
    update_all();
    double Tend, a2end; measure(&Tend, &a2end);
    double tsamp = tnow - t_start_samp;
    /* dissipation per particle per unit time vs injection d*D */
    double diss_rate = Ediss / ((double)N * tsamp);
    double haff_slope = 0;
    if (nsnap > 2 && !timed) haff_slope = (nsnap * Sxy - Sx * Sy) / (nsnap * Sxx - Sx * Sx);
    double cd = 2.0 * pow(M_PI, 0.5 * (d - 1)) / (d * tgamma(0.5 * d));
    printf("RUN d=%d N=%ld alpha=%g D=%g seed=%llu nsnap=%ld Tmean=%.8g a2mean=%.8g "
           "nu_ratio=%.8g diss_over_inj=%.8g haff_slope_ratio=%.8g Tend=%.6g tend=%.6g "
           "nacc=%ld ncand=%ld acc_frac=%.5f viol=%ld raise_coll=%ld wall=%.3f "
           "coll_per_s=%.4g cand_per_s=%.4g wall_samp=%.3f\n",
           d, N, alpha, Dn, (unsigned long long)seed, nsnap,
           nsnap ? sumT / nsnap : 0, nsnap ? suma2 / nsnap : 0,
           n_nuratio ? sum_nuratio / n_nuratio : 0,
           Dn > 0 ? diss_rate / (d * Dn) : 0,
           haff_slope / (0.5 * cd * (1 - alpha * alpha)),
           Tend, tnow, nacc, ncand, (double)nacc / ncand, n_viol, n_raise_coll, wall,
           nacc / wall, ncand / wall, wall_samp);
    (void)nacc_start_samp;
    if (ts) fclose(ts);
    free(v); free(tl);
    return 0;
}
