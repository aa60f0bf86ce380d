/* ==========================================================================
 * fm_integrate.c -- time integration of a generated model over crank turns
 *
 * Linked into the shared library of a model (flexmech_auto.native
 * build_shared_library, extra_sources) next to its FUNC, never into AUTO's
 * executables.  Used by flexmech_auto/simulation.py (`flexmech simulate`).
 *
 * The drive is put on its circle: the oscillator state is (sin u, cos u), u
 * the crank angle, so the independent coordinates and their speeds
 * y = U(1..n), n = NDIM - 2, obey the 2 pi-periodic ODE  y' = f(y, u)
 * (' = d/du) that FUNC gives in its first n components.  fm_sim_turns()
 * integrates it turn by turn from u = 0 to u = 2 pi (each turn ends exactly
 * on the Poincare section u = 0 mod 2 pi), optionally with one tangent vector
 * of the variational equations  v' = J(y, u) v,  J = df/dy the top-left
 * n x n block of FUNC's own dfdu (IJAC = 1), renormalised once per turn, for
 * the largest Lyapunov exponent.
 *
 * The integrator is DOP853 (Hairer, Norsett & Wanner, "Solving Ordinary
 * Differential Equations I", 2nd ed., sec. II.10; Hairer's Fortran code
 * dop853.f), with the coefficients and the step-size control of scipy's
 * DOP853 (scipy/integrate/_ivp/rk.py, dop853_coefficients.py): the same
 * 12-stage step with FSAL, the combined 5th/3rd-order error estimate, RMS
 * norm with scale atol + rtol max(|y_old|, |y_new|), safety 0.9, step factor
 * within [0.2, 10] (at most 1 right after a rejection), error exponent -1/8,
 * and scipy's initial-step selection.  Why a loop of our own and not a
 * library: bench/README-simulate.md (measured options).
 *
 * Re-entrant: all state is in the caller's arguments and malloc'd workspace,
 * so two threads may integrate at once (the ctypes call releases the GIL).
 * C99.
 * ========================================================================== */
#define WRAPPER              /* auto_f2c.h: declare `user` (the model's FUNC), do not define it */
#include "auto_f2c.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define FM_TWO_PI_INT 6.283185307179586476925286766559

/* Status codes of fm_sim_turns. */
enum {
    FM_SIM_OK = 0,
    FM_SIM_FUNC_FAILED = 1,    /* FUNC returned nonzero (the mechanism cannot assemble) or a non-finite f */
    FM_SIM_STEP_TOO_SMALL = 2, /* the step size fell below 10 ulp of u */
    FM_SIM_TOO_MANY_STEPS = 3, /* more than FM_SIM_MAX_STEPS steps in one turn */
    FM_SIM_BAD_ARGUMENT = 4,
    FM_SIM_NO_MEMORY = 5
};
/* Steps (accepted or not) allowed in one turn.  A bounded motion takes 30-110 steps a
 * turn at rtol 1e-10 and ~300 at 1e-13; one that runs into a configuration where the
 * mechanism stops assembling takes ever smaller steps (68 000 in the turn that failed at
 * M = 9.2, R1 = 0.087, V = 0.39, 0.5 s of CPU against 0.1 s for 300 bounded turns):
 * 10 000 ends such a turn early, as FM_SIM_TOO_MANY_STEPS. */
#define FM_SIM_MAX_STEPS 10000

/* DOP853 (scipy's dop853_coefficients.py, values as doubles). */
#define NS 12
static const double C_[NS] = {
    0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726,
    0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6, 0.8571428571428571, 1.0};
static const double A_[NS][NS] = {
    {0},
    {0.05260015195876773},
    {0.0197250569845379, 0.0591751709536137},
    {0.02958758547680685, 0.0, 0.08876275643042054},
    {0.2413651341592667, 0.0, -0.8845494793282861, 0.924834003261792},
    {0.037037037037037035, 0.0, 0.0, 0.17082860872947386, 0.12546768756682242},
    {0.037109375, 0.0, 0.0, 0.17025221101954405, 0.06021653898045596, -0.017578125},
    {0.03709200011850479, 0.0, 0.0, 0.17038392571223998, 0.10726203044637328, -0.015319437748624402,
     0.008273789163814023},
    {0.6241109587160757, 0.0, 0.0, -3.3608926294469414, -0.868219346841726, 27.59209969944671,
     20.154067550477894, -43.48988418106996},
    {0.47766253643826434, 0.0, 0.0, -2.4881146199716677, -0.590290826836843, 21.230051448181193,
     15.279233632882423, -33.28821096898486, -0.020331201708508627},
    {-0.9371424300859873, 0.0, 0.0, 5.186372428844064, 1.0914373489967295, -8.149787010746927,
     -18.52006565999696, 22.739487099350505, 2.4936055526796523, -3.0467644718982196},
    {2.273310147516538, 0.0, 0.0, -10.53449546673725, -2.0008720582248625, -17.9589318631188,
     27.94888452941996, -2.8589982771350235, -8.87285693353063, 12.360567175794303, 0.6433927460157636}};
static const double B_[NS] = {
    0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585,
    0.3111643669578199, -0.1521609496625161, 0.20136540080403034, 0.04471061572777259};
static const double E3_[NS] = {
    -0.18980075407240762, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585,
    -0.4226823213237919, -0.1521609496625161, 0.20136540080403034, 0.02265179219836082};
static const double E5_[NS] = {
    0.01312004499419488, 0.0, 0.0, 0.0, 0.0, -1.2251564463762044, -0.4957589496572502, 1.6643771824549864,
    -0.35032884874997366, 0.3341791187130175, 0.08192320648511571, -0.022355307863886294};
#define SAFETY 0.9
#define MIN_FACTOR 0.2
#define MAX_FACTOR 10.0

typedef struct {
    int ndim, n, m;          /* FUNC's NDIM, independent part n, integrated size m (n or 2n) */
    const double *par;
    double *u, *f, *dfdu, *dfdp;
    long nfev;
} Rhs;

/* y' (and v' = J v when m == 2n) at crank angle t; nonzero when FUNC fails. */
static int eval(Rhs *r, double t, const double *y, double *dy)
{
    const int n = r->n, nd = r->ndim, tangent = r->m > n;
    memcpy(r->u, y, (size_t)n * sizeof(double));
    r->u[n] = sin(t);
    r->u[n + 1] = cos(t);
    int rc = user.func(nd, r->u, NULL, r->par, tangent ? 1 : 0, r->f, r->dfdu, r->dfdp);
    r->nfev++;
    if (rc != 0)
        return 1;
    for (int i = 0; i < n; ++i) {
        if (!isfinite(r->f[i]))
            return 1;
        dy[i] = r->f[i];
    }
    if (tangent) {
        const double *v = y + n;
        for (int i = 0; i < n; ++i) {
            double s = 0.0;
            for (int j = 0; j < n; ++j)
                s += r->dfdu[i + j * nd] * v[j];    /* AUTO's dfdu is column-major */
            if (!isfinite(s))
                return 1;
            dy[n + i] = s;
        }
    }
    return 0;
}

static double rms(int m, const double *x, const double *scale)
{
    double s = 0.0;
    for (int i = 0; i < m; ++i) {
        const double q = x[i] / scale[i];
        s += q * q;
    }
    return sqrt(s / m);
}

/* scipy's select_initial_step (Hairer's), error estimator order 7. */
static int initial_step(Rhs *r, double t0, const double *y0, const double *f0, double span, double rtol,
                        double atol, double *work, double *h)
{
    const int m = r->m;
    double *scale = work, *y1 = work + m, *f1 = work + 2 * m;
    for (int i = 0; i < m; ++i) scale[i] = atol + fabs(y0[i]) * rtol;
    const double d0 = rms(m, y0, scale), d1 = rms(m, f0, scale);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (h0 > span) h0 = span;
    for (int i = 0; i < m; ++i) y1[i] = y0[i] + h0 * f0[i];
    if (eval(r, t0 + h0, y1, f1))
        return 1;
    for (int i = 0; i < m; ++i) y1[i] = f1[i] - f0[i];
    const double d2 = rms(m, y1, scale) / h0;
    double h1;
    if (d1 <= 1e-15 && d2 <= 1e-15)
        h1 = fmax(1e-6, h0 * 1e-3);
    else
        h1 = pow(0.01 / fmax(d1, d2), 1.0 / 8.0);
    *h = fmin(fmin(100.0 * h0, h1), span);
    return 0;
}

/* Integrate `turns` crank turns.
 *
 *   ndim, npar : FUNC's NDIM (independent part n = ndim - 2) and NPAR
 *   par        : PAR(1..npar), V included
 *   y          : n doubles, in: the state at u = 0; out: the state after the last turn
 *   v          : n doubles or NULL; in: a tangent vector (nonzero), out: the unit tangent
 *                after the last turn.  NULL: no variational equations.
 *   turns      : how many turns
 *   rtol, atol : DOP853's tolerances on y.  The tangent v rides along on y's steps and is
 *                not in the error norm: the variational equations have y's own time scales,
 *                and the exponent needs v to ~1e-4, not to rtol (with v in the norm, 2-3x as
 *                many rejected steps, measured, bench/README-simulate.md)
 *   h          : in/out: the step size to start with (<= 0: chosen as scipy does); on
 *                return, the step size to go on with
 *   points     : turns * n doubles or NULL: the state at the end of every turn (row k:
 *                after turn k + 1)
 *   log_growth : turns doubles or NULL (only with v): ln |v| at the end of each turn, v
 *                renormalised to |v| = 1 at the start of each
 *   stats      : 3 longs or NULL, incremented: FUNC calls, accepted steps, rejected steps
 *
 * Returns FM_SIM_OK or another FM_SIM_ status; on failure y and v hold the state at the
 * start of the turn that failed and *h the last step size tried. */
int fm_sim_turns(int ndim, int npar, const double *par, double *y, double *v, int turns, double rtol,
                 double atol, double *h, double *points, double *log_growth, long *stats)
{
    if (ndim < 3 || npar < 1 || turns < 0 || !(rtol > 0) || !(atol > 0) || y == NULL || h == NULL)
        return FM_SIM_BAD_ARGUMENT;
    const int n = ndim - 2, m = v != NULL ? 2 * n : n;
    const size_t nk = (size_t)(NS + 1) * (size_t)m;
    double *mem = malloc(sizeof(double) * ((size_t)ndim * (2 + (size_t)ndim + (size_t)npar) + nk + 7 * (size_t)m));
    if (mem == NULL)
        return FM_SIM_NO_MEMORY;
    Rhs r;
    r.ndim = ndim; r.n = n; r.m = m; r.par = par; r.nfev = 0;
    r.u = mem;
    r.f = r.u + ndim;
    r.dfdu = r.f + ndim;
    r.dfdp = r.dfdu + (size_t)ndim * ndim;
    double *K = r.dfdp + (size_t)ndim * npar;      /* K[s*m + i], stage s; K[NS] = f(y_new) */
    double *x = K + nk, *xnew = x + m, *tmp = xnew + m, *scale = tmp + m, *work = scale + m;  /* work: 3m */
    long accepted = 0, rejected = 0;
    int status = FM_SIM_OK;
    const double T = FM_TWO_PI_INT;

    memcpy(x, y, (size_t)n * sizeof(double));
    if (v != NULL) {
        double norm = 0.0;
        for (int i = 0; i < n; ++i) norm += v[i] * v[i];
        norm = sqrt(norm);
        if (!(norm > 0) || !isfinite(norm)) { free(mem); return FM_SIM_BAD_ARGUMENT; }
        for (int i = 0; i < n; ++i) x[n + i] = v[i] / norm;
    }
    double h_abs = *h;
    for (int turn = 0; turn < turns && status == FM_SIM_OK; ++turn) {
        double t = 0.0;
        if (eval(&r, t, x, K)) { status = FM_SIM_FUNC_FAILED; break; }
        if (!(h_abs > 0) && initial_step(&r, t, x, K, T, rtol, atol, work, &h_abs)) {
            status = FM_SIM_FUNC_FAILED; break;
        }
        long steps = 0;
        while (t < T) {
            const double min_step = 10.0 * fabs(nextafter(t, INFINITY) - t);
            if (h_abs < min_step) h_abs = min_step;
            int accepted_step = 0, was_rejected = 0;
            while (!accepted_step) {
                if (h_abs < min_step) { status = FM_SIM_STEP_TOO_SMALL; break; }
                if (++steps > FM_SIM_MAX_STEPS) { status = FM_SIM_TOO_MANY_STEPS; break; }
                double t_new = t + h_abs, h_try = h_abs;
                int truncated = 0;
                if (t_new >= T) { t_new = T; truncated = t_new - t < h_abs; }
                const double hh = t_new - t;
                /* the stages (K[0] = f(t, x) is there) */
                int failed = 0;
                for (int s = 1; s < NS && !failed; ++s) {
                    for (int i = 0; i < m; ++i) {
                        double acc = 0.0;
                        for (int j = 0; j < s; ++j) acc += A_[s][j] * K[j * m + i];
                        tmp[i] = x[i] + hh * acc;
                    }
                    failed = eval(&r, t + C_[s] * hh, tmp, K + s * m);
                }
                if (!failed) {
                    for (int i = 0; i < m; ++i) {
                        double acc = 0.0;
                        for (int j = 0; j < NS; ++j) acc += B_[j] * K[j * m + i];
                        xnew[i] = x[i] + hh * acc;
                    }
                    failed = eval(&r, t_new, xnew, K + NS * m);
                }
                double err = INFINITY;
                if (!failed) {
                    double e5 = 0.0, e3 = 0.0;
                    for (int i = 0; i < n; ++i) {          /* the state's error only (see above) */
                        double a5 = 0.0, a3 = 0.0;
                        for (int j = 0; j < NS; ++j) { a5 += E5_[j] * K[j * m + i]; a3 += E3_[j] * K[j * m + i]; }
                        const double sc = atol + fmax(fabs(x[i]), fabs(xnew[i])) * rtol;
                        a5 /= sc; a3 /= sc;
                        e5 += a5 * a5; e3 += a3 * a3;
                    }
                    if (e5 == 0.0 && e3 == 0.0)
                        err = 0.0;
                    else
                        err = fabs(hh) * e5 / sqrt((e5 + 0.01 * e3) * n);
                }
                /* A failed FUNC (e.g. a stage where the mechanism cannot assemble) counts as a
                 * rejected step: retried with a step 5x smaller, down to min_step. */
                if (err < 1.0) {
                    double factor = err == 0.0 ? MAX_FACTOR : fmin(MAX_FACTOR, SAFETY * pow(err, -1.0 / 8.0));
                    if (was_rejected) factor = fmin(1.0, factor);
                    h_abs = hh * factor;
                    if (truncated && h_abs < h_try) h_abs = h_try;   /* the end of the turn cut this step */
                    accepted_step = 1;
                    ++accepted;
                    t = t_new;
                    memcpy(x, xnew, (size_t)m * sizeof(double));
                    memcpy(K, K + NS * m, (size_t)m * sizeof(double));   /* FSAL */
                } else {
                    h_abs = hh * (isfinite(err) ? fmax(MIN_FACTOR, SAFETY * pow(err, -1.0 / 8.0)) : MIN_FACTOR);
                    was_rejected = 1;
                    ++rejected;
                }
            }
            if (status != FM_SIM_OK) break;
        }
        if (status != FM_SIM_OK) break;
        /* the end of the turn: the Poincare point, and the tangent's growth */
        memcpy(y, x, (size_t)n * sizeof(double));
        if (points != NULL) memcpy(points + (size_t)turn * n, x, (size_t)n * sizeof(double));
        if (v != NULL) {
            double norm = 0.0;
            for (int i = 0; i < n; ++i) norm += x[n + i] * x[n + i];
            norm = sqrt(norm);
            if (!(norm > 0) || !isfinite(norm)) { status = FM_SIM_FUNC_FAILED; break; }
            if (log_growth != NULL) log_growth[turn] = log(norm);
            for (int i = 0; i < n; ++i) { x[n + i] /= norm; v[i] = x[n + i]; }
        }
    }
    *h = h_abs;
    if (stats != NULL) { stats[0] += r.nfev; stats[1] += accepted; stats[2] += rejected; }
    free(mem);
    return status;
}
