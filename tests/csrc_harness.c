/* ==========================================================================
 * csrc_harness.c -- C test driver for csrc/ (used by tests/test_csrc.py only)
 *
 * Library part (always compiled): the rigid slider-crank loop closure as an
 * fm_constraint_fn, written exactly as generated code would write it, and a
 * ctypes-friendly wrapper around fm_newton_constraints().
 *
 * Program part (-DFM_HARNESS_MAIN): calls fm_report_failure() repeatedly,
 * from one thread or from several (-DFM_HARNESS_THREADS, needs pthreads),
 * so the test can check that stderr gets exactly one line.
 * ========================================================================== */
#include <math.h>
#include <stddef.h>

#include "fm_support.h"

/* Dependent coordinates x = (phi, S) of the rigid slider-crank:
 *   u   crank angle (independent), R1 crank length, l = 1 - pi^2 gamma^2 / 4
 *   connecting-rod length (foreshortened by the first bending mode, gamma
 *   its amplitude), phi rod angle, S slider position; lengths scaled by the
 *   rod length.  Loop closure
 *     Phi1 = R1 sin u + l sin phi
 *     Phi2 = S + l cos phi + R1 cos u - (1 + R1)
 *   Jacobian (row-major d Phi_i / d x_j):
 *     [ l cos phi   0 ]
 *     [-l sin phi   1 ]                                                    */
#define HARNESS_MAX_RECORD 64

typedef struct {
    double u, r1, l;
    int n_calls;                          /* callback evaluations seen     */
    double residual[HARNESS_MAX_RECORD];  /* max|Phi| at each evaluation   */
} slider_crank_ctx;

static void slider_crank_constraints(int m, const double *x, void *ctx,
                                     double *phi, double *jac)
{
    slider_crank_ctx *c = (slider_crank_ctx *)ctx;
    const double rod = x[0], s = x[1];
    (void)m;   /* always 2 */

    phi[0] = c->r1 * sin(c->u) + c->l * sin(rod);
    phi[1] = s + c->l * cos(rod) + c->r1 * cos(c->u) - (1.0 + c->r1);

    jac[0 * 2 + 0] = c->l * cos(rod);
    jac[0 * 2 + 1] = 0.0;
    jac[1 * 2 + 0] = -c->l * sin(rod);
    jac[1 * 2 + 1] = 1.0;

    if (c->n_calls < HARNESS_MAX_RECORD) {
        const double r0 = fabs(phi[0]), r1 = fabs(phi[1]);
        c->residual[c->n_calls] = r0 > r1 ? r0 : r1;
    }
    ++c->n_calls;
}

/* Solve the slider-crank closure from the guess x[2] (overwritten).
 * residuals (may be NULL) receives max|Phi| of each evaluation, up to
 * HARNESS_MAX_RECORD.  Returns the fm_ status; *iterations as in the API. */
int harness_slider_crank_newton(double u, double r1, double gamma, double *x,
                                int *iterations, double *residuals)
{
    slider_crank_ctx ctx;
    double work[2 * 2 + 2];
    int ipiv[2];

    ctx.u = u;
    ctx.r1 = r1;
    const double pi = 0.5 * FM_TWO_PI;
    ctx.l = 1.0 - pi * pi * gamma * gamma / 4.0;
    ctx.n_calls = 0;

    const int status = fm_newton_constraints(2, x, slider_crank_constraints, &ctx,
                                             work, ipiv, iterations);
    if (residuals != NULL) {
        const int n = ctx.n_calls < HARNESS_MAX_RECORD ? ctx.n_calls : HARNESS_MAX_RECORD;
        for (int i = 0; i < n; ++i)
            residuals[i] = ctx.residual[i];
    }
    return status;
}

#ifdef FM_HARNESS_MAIN
#include <stdio.h>

#ifdef FM_HARNESS_THREADS
#include <pthread.h>

static void *report_many(void *arg)
{
    (void)arg;
    for (int i = 0; i < 100; ++i)
        fm_report_failure("constraint Newton did not converge (mechanism cannot assemble)",
                          "at u=1.5708, gamma=0.05");
    return NULL;
}
#endif

int main(void)
{
#ifdef FM_HARNESS_THREADS
    enum { N_THREADS = 8 };
    pthread_t tid[N_THREADS];
    for (int i = 0; i < N_THREADS; ++i)
        pthread_create(&tid[i], NULL, report_many, NULL);
    for (int i = 0; i < N_THREADS; ++i)
        pthread_join(tid[i], NULL);
#else
    fm_report_failure("constraint Newton did not converge (mechanism cannot assemble)",
                      "at u=1.5708, gamma=0.05");
    fm_report_failure("singular augmented matrix", "at u=0.1, gamma=0.05");
#endif
    return 0;
}
#endif /* FM_HARNESS_MAIN */
