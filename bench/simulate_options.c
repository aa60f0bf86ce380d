/* bench/simulate_options.c -- the other integrators of bench/simulate_options.py, on the
 * same compiled FUNC (never part of the package; bench/README-simulate.md):
 *   fm_rhs_plain: y' = f(y, u) with the signature numbalsoda calls (its lsoda / dop853
 *                 take the address of a C function: no Python in their loop);
 *   fm_sim_turns_gsl: the turn loop on GSL's odeiv2 driver (rk8pd: Prince-Dormand
 *                 8(9); msadams: variable-order Adams), with -DFM_WITH_GSL against
 *                 Debian's libgsl-dev (GPL-3: never linked into the MIT package). */
#define WRAPPER
#include "auto_f2c.h"
#include <math.h>
#include <string.h>

static int plain_ndim = 4;
void fm_rhs_plain_set(int ndim) { plain_ndim = ndim; }

/* numbalsoda's signature: rhs(t, u, du, p), p = PAR(1..NPAR). */
void fm_rhs_plain(double t, const double *y, double *dy, const double *p)
{
    double u[64], f[64];
    const int n = plain_ndim - 2;
    memcpy(u, y, (size_t)n * sizeof(double));
    u[n] = sin(t);
    u[n + 1] = cos(t);
    user.func(plain_ndim, u, NULL, p, 0, f, NULL, NULL);
    memcpy(dy, f, (size_t)n * sizeof(double));
}

#ifdef FM_WITH_GSL
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

typedef struct { int ndim, n; const double *par; double u[64], f[64]; long nfev; } Ctx;

static int rhs(double t, const double y[], double dydt[], void *params)
{
    Ctx *c = (Ctx *)params;
    memcpy(c->u, y, (size_t)c->n * sizeof(double));
    c->u[c->n] = sin(t);
    c->u[c->n + 1] = cos(t);
    c->nfev++;
    if (user.func(c->ndim, c->u, NULL, c->par, 0, c->f, NULL, NULL) != 0) return GSL_EBADFUNC;
    memcpy(dydt, c->f, (size_t)c->n * sizeof(double));
    return GSL_SUCCESS;
}

/* method 0: rk8pd, 1: msadams.  Returns 0 or GSL's status. */
int fm_sim_turns_gsl(int method, int ndim, const double *par, double *y, int turns, double rtol, double atol,
                     double *points, long *nfev)
{
    if (ndim > 64) return -1;
    Ctx c = {ndim, ndim - 2, par, {0}, {0}, 0};
    gsl_odeiv2_system sys = {rhs, NULL, (size_t)(ndim - 2), &c};
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, method == 0 ? gsl_odeiv2_step_rk8pd
                                                         : gsl_odeiv2_step_msadams, 1e-3, atol, rtol);
    const double T = 6.283185307179586476925286766559;
    int status = 0;
    double t = 0.0;                /* one continuous integration, stopping at every u = k 2 pi */
    for (int k = 0; k < turns && status == 0; ++k) {
        status = gsl_odeiv2_driver_apply(d, &t, (k + 1) * T, y);
        if (points) memcpy(points + (size_t)k * (ndim - 2), y, (size_t)(ndim - 2) * sizeof(double));
    }
    gsl_odeiv2_driver_free(d);
    *nfev = c.nfev;
    return status;
}
#endif
