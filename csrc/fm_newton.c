/* ==========================================================================
 * fm_newton.c -- Newton-Raphson for the holonomic constraints, and failure
 *                reporting
 *
 * Generalized-coordinate partitioning (Beale & Lee 1996; Wehage & Haug 1982):
 * the state AUTO continues holds only the independent coordinates, so every
 * FUNC call recovers the dependent ones x from
 *   Phi(x; q_indep, t, p) = 0,    x_{k+1} = x_k - J(x_k)^-1 Phi(x_k),
 * with J = dPhi/dx (ROW-MAJOR, see fm_support.h).  Acceptance tests and
 * iteration limit are the named constants in fm_support.h.
 * ========================================================================== */
#include <math.h>
#include <stdio.h>

#include "fm_support.h"

/* max_i |v_i|; the max-norm is used throughout because the tolerances are
 * per-coordinate statements ("every constraint closes to 1e-12"). */
static double max_abs(int n, const double *v)
{
    double r = 0.0;
    for (int i = 0; i < n; ++i) {
        if (fabs(v[i]) > r)
            r = fabs(v[i]);
    }
    return r;
}

static int all_finite(int n, const double *v)
{
    for (int i = 0; i < n; ++i) {
        if (!isfinite(v[i]))
            return 0;
    }
    return 1;
}

int fm_newton_constraints(int m, double *x, fm_constraint_fn fn, void *ctx,
                          double *work, int *ipiv, int *iterations)
{
    double *jac = work;            /* m*m, row-major dPhi/dx              */
    double *phi = work + m * m;    /* m: Phi(x), then overwritten by dx   */
    int evaluations = 0;
    int status = FM_NO_CONVERGENCE;

    if (m <= 0) {
        status = FM_OK;            /* nothing is dependent: trivially assembled */
        goto done;
    }
    if (!all_finite(m, x)) {
        status = FM_NOT_FINITE;    /* NaN guess: usually a NaN state from AUTO */
        goto done;
    }

    while (evaluations < FM_NEWTON_MAXITER) {
        fn(m, x, ctx, phi, jac);
        ++evaluations;
        if (!all_finite(m, phi) || !all_finite(m * m, jac)) {
            status = FM_NOT_FINITE;
            goto done;
        }
        const double residual = max_abs(m, phi);

        /* The Jacobian is factored even when the residual already passes:
         * a singular J at the solution is a dead point, where q_dep is not a
         * function of q_indep and GCP is invalid, so it must not pass as OK. */
        status = fm_lu_factor(m, jac, ipiv);
        if (status != FM_OK)
            goto done;
        for (int i = 0; i < m; ++i)
            phi[i] = -phi[i];
        fm_lu_solve(m, jac, ipiv, phi);   /* phi now holds dx = -J^-1 Phi */
        if (!all_finite(m, phi)) {
            status = FM_NOT_FINITE;
            goto done;
        }

        const double step = max_abs(m, phi);
        const double scale = 1.0 + max_abs(m, x);
        for (int i = 0; i < m; ++i)
            x[i] += phi[i];

        if (residual <= FM_NEWTON_TOL && step <= FM_NEWTON_STEP_TOL * scale) {
            /* x is now x_k + dx_k; under quadratic convergence its error is
             * O(|dx_k|^2), i.e. at rounding level (fm_support.h) */
            status = FM_OK;
            goto done;
        }
        status = FM_NO_CONVERGENCE;
    }

done:
    if (iterations != NULL)
        *iterations = evaluations;
    return status;
}

/* The only static mutable state in csrc/ (fm_support.h): set by the first
 * fm_report_failure() call.  It only ever goes 0 -> 1. */
static int fm_failure_reported = 0;

void fm_report_failure(const char *what, const char *detail)
{
#if defined(__GNUC__)
    /* atomic test-and-set: AUTO may call FUNC from several OpenMP threads */
    if (__sync_lock_test_and_set(&fm_failure_reported, 1) != 0)
        return;
#else
    /* C99 has no atomics: two threads failing at the same instant could both
     * print, which is harmless (one extra line). */
    if (fm_failure_reported)
        return;
    fm_failure_reported = 1;
#endif
    fprintf(stderr, "flexmech: %s%s%s (further failures are not reported)\n",
            what != NULL ? what : "failure",
            (detail != NULL && detail[0] != '\0') ? " " : "",
            detail != NULL ? detail : "");
    fflush(stderr);
}

const char *fm_status_name(int status)
{
    switch (status) {
    case FM_OK:             return "FM_OK";
    case FM_SINGULAR:       return "FM_SINGULAR";
    case FM_NO_CONVERGENCE: return "FM_NO_CONVERGENCE";
    case FM_NOT_FINITE:     return "FM_NOT_FINITE";
    default:                return "FM_UNKNOWN_STATUS";
    }
}
