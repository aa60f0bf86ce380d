/* ==========================================================================
 * forced_oscillator.c -- AUTO-07p user file for the runner's smoke test
 *
 * Hand-written (not generated): the linear forced oscillator
 *     x'' + 2 zeta x' + x = A cos(Omega t),
 * made autonomous with the appended oscillator of AUTO's demo `frc`
 *     s' =  s + Omega c - s (s^2 + c^2),   c' = -Omega s + c - c (s^2 + c^2),
 * whose attracting circle is s = sin(Omega t), c = cos(Omega t).  The exact periodic
 * response x = Re(H A e^{i Omega t}), H = 1 / (1 - Omega^2 + 2 i zeta Omega), has the
 * amplitude |H| A that the test compares against.
 * ========================================================================== */
#include <math.h>
#include "auto_f2c.h"

enum { U_X = 0, U_XDOT = 1, U_S = 2, U_C = 3 };
enum {
    P_OMEGA = 0,      /* PAR(1): forcing frequency / natural frequency [-]        */
    P_FORCE = 1,      /* PAR(2): forcing amplitude A [-]                           */
    P_ZETA = 2,       /* PAR(3): damping ratio [-]                                 */
    P_AMPLITUDE = 3,  /* PAR(4): output, sqrt(2) * L2 norm of x over one period    */
    P_PERIOD = 10     /* PAR(11): AUTO's slot for the period of a periodic orbit   */
};

static const double TWO_PI = 6.283185307179586476925286766559;

int func(integer ndim, const doublereal *u, const integer *icp,
         const doublereal *par, integer ijac,
         doublereal *f, doublereal *dfdu, doublereal *dfdp)
{
    const double x = u[U_X], xdot = u[U_XDOT], s = u[U_S], c = u[U_C];
    const double omega = par[P_OMEGA], force = par[P_FORCE], zeta = par[P_ZETA];
    const double r2 = s * s + c * c;

    f[U_X] = xdot;
    f[U_XDOT] = force * c - 2.0 * zeta * xdot - x;
    f[U_S] = s + omega * c - s * r2;
    f[U_C] = -omega * s + c - c * r2;
    (void)ndim; (void)icp; (void)ijac; (void)dfdu; (void)dfdp;  /* JAC=0 */
    return 0;
}

/* The exact periodic orbit at the starting Omega, on AUTO's scaled time t in [0, 1]. */
int stpnt(integer ndim, doublereal t, doublereal *u, doublereal *par)
{
    const double omega = 0.5, force = 1.0, zeta = 0.1;
    const double re = 1.0 - omega * omega, im = 2.0 * zeta * omega, den = re * re + im * im;
    const double h_re = re / den, h_im = -im / den;   /* H = 1 / (re + i im) */
    const double wt = TWO_PI * t;

    par[P_OMEGA] = omega;
    par[P_FORCE] = force;
    par[P_ZETA] = zeta;
    par[P_AMPLITUDE] = force * sqrt(h_re * h_re + h_im * h_im);
    par[P_PERIOD] = TWO_PI / omega;
    u[U_X] = force * (h_re * cos(wt) - h_im * sin(wt));
    u[U_XDOT] = -force * omega * (h_re * sin(wt) + h_im * cos(wt));
    u[U_S] = sin(wt);
    u[U_C] = cos(wt);
    (void)ndim;
    return 0;
}

/* Not used: IPS=2 supplies the periodicity conditions itself. */
int bcnd(integer ndim, const doublereal *par, const integer *icp, integer nbc,
         const doublereal *u0, const doublereal *u1, integer ijac,
         doublereal *fb, doublereal *dbc) { return 0; }

/* Not used: no integral conditions beyond AUTO's phase condition. */
int icnd(integer ndim, const doublereal *par, const integer *icp, integer nint,
         const doublereal *u, const doublereal *uold, const doublereal *udot,
         const doublereal *upold, integer ijac, doublereal *fi, doublereal *dint) { return 0; }

/* Not used: no optimization problem. */
int fopt(integer ndim, const doublereal *u, const integer *icp,
         const doublereal *par, integer ijac, doublereal *fs, doublereal *dfdu,
         doublereal *dfdp) { return 0; }

/* Amplitude of x: for x = X cos(...), the L2 norm over the period is X / sqrt(2). */
int pvls(integer ndim, const doublereal *u, doublereal *par)
{
    par[P_AMPLITUDE] = sqrt(2.0) * getp("NRM", U_X + 1, u);   /* getp takes AUTO's 1-based index */
    (void)ndim;
    return 0;
}
