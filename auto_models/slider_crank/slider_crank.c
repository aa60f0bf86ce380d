/* ==========================================================================
 * slider_crank.c -- AUTO-07p user equations for mechanism `slider_crank`
 *
 * GENERATED FILE -- DO NOT EDIT.
 *   generator    : flexmech_auto 0.1.0, flexmech_auto/codegen/auto_c.py
 *   model        : flexmech_auto.mechanisms.slider_crank:slider_crank(n_modes=1, kinematics='simplified')
 *   content hash : sha256:865cb24535925ba9230fd53c26a64b8e87f2136117ae6fab012693780b5f034e  (of everything below this header)
 *   regenerate   : python -m flexmech_auto generate slider_crank
 * ========================================================================== */
/*
 * Slider-crank with a flexible connecting rod (Beale & Lee 1996, section 4.1, Fig. 3):
 * rigid crank R1 = a/L at constant speed, pinned-pinned rod with one bending mode
 * gamma = q1/L (eq. 22), floating frame from the crank pin, foreshortening of the tip,
 * slider of mass M = Ms/(mbar L) under the force F; the paper's simplified kinetic energy
 * (eq. 24-25).  Non-dimensional (eq. 34): V = crank speed / first natural frequency of
 * the pinned-pinned rod, mu1 the modal damping of eq. 35.  Equations (35)-(39).
 *
 * Generalized-coordinate partitioning (Beale & Lee 1996, section 3), done in FUNC:
 *   step 1: from the independent (elastic) coordinates in AUTO's state and the crank
 *           angle, Newton-Raphson on the loop closure Phi(q, u) = 0 (eq. 5) for the
 *           dependent coordinates, then their velocities from Phi_q q' = -Phi_u;
 *   step 2: Gaussian elimination (partial pivoting) of eq. 12/14,
 *               [ M      -Phi_q^T ] [ q''    ]   [ Q ]
 *               [ Phi_q   0       ] [ Lambda ] = [ g ],   g = -(Phi_q q')_q q' - 2 Phi_qu q' - Phi_uu (eq. 13);
 *   step 3: return the independent coordinates' derivatives.
 * Time is the crank angle u (' = d/du): the drive makes the equations 2 pi-periodic in
 * u, made autonomous by the oscillator of AUTO demo `frc`,
 *     xs' = xs + yc - xs (xs^2 + yc^2),   yc' = -xs + yc - yc (xs^2 + yc^2),
 * whose attracting circle is xs = sin u, yc = cos u; the period PAR(11) is 2 pi.
 * Storage: the matrices below are row-major (fm_support.h); AUTO's dfdu is column-major
 * (ARRAY2D).  JAC=-1: FUNC gives dfdu analytically, AUTO differences in the parameters.
 */
#include <math.h>
#include <stdio.h>
#include "auto_f2c.h"
#include "fm_support.h"   /* csrc/: fm_gauss_solve, fm_newton_constraints, fm_partition_* */

#ifdef FM_INCLUDE_CSRC
/* AUTO's own CLUI compiles only this file: slider_crank.auto defines FM_INCLUDE_CSRC so the
 * support library is compiled into the same object.  flexmech's runner links csrc/. */
#include "fm_linalg.c"
#include "fm_newton.c"
#include "fm_partition.c"
#endif

/* State vector u[] (0-based here; AUTO's U(i) is u[i-1]). */
enum {
    U_GAMMA = 0,              /* U(1) */
    U_GAMMA_D = 1,            /* U(2) */
    U_XS = 2,                 /* oscillator, sin(crank angle) on its circle */
    U_YC = 3,                 /* oscillator, cos(crank angle) on its circle */
    NDIM_MODEL = 4
};

/* Parameter vector par[] (0-based; AUTO's PAR(i) is par[i-1]). */
enum {
    P_R1 = 0,                 /* PAR(1): crank length over rod length */
    P_V = 1,                  /* PAR(2): crank speed over the rod's first pinned-pinned bending frequency */
    P_M = 2,                  /* PAR(3): slider mass over rod mass */
    P_MU1 = 3,                /* PAR(4): modal damping coefficient (per modal mass) */
    P_F = 4,                  /* PAR(5): gas force on the slider, > 0 compresses the rod */
    P_AMPLITUDE = 5,          /* PAR(6): output, max |gamma| over the orbit */
    P_MAX_GAMMA = 6,          /* PAR(7): output, max gamma over the orbit */
    P_MIN_GAMMA = 7,          /* PAR(8): output, min gamma over the orbit */
    P_PERIOD = 10             /* PAR(11): AUTO's slot for the period of a periodic orbit */
};

/* Generalized coordinates q = (independent, dependent) and multipliers Lambda. */
enum {
    Q_GAMMA = 0,
    Q_PHI = 1,
    Q_S = 2,
    N_Q = 3,           /* generalized coordinates */
    N_INDEP = 1,       /* independent (elastic) coordinates, carried by AUTO */
    N_CON = 2,         /* loop-closure constraints = dependent coordinates */
    N_AUG = N_Q + N_CON    /* size of the eq. 14 system: q'' and Lambda */
};

/* What the loop-closure Newton needs besides the dependent coordinates. */
typedef struct {
    double crank_angle;
    double gamma_;
    double R1;
} AssemblyContext;

/* Phi(q, u) (eq. 5) and its Jacobian with respect to the dependent coordinates,
 * dPhi/dq_dep (row-major, N_CON x N_CON), at x = the dependent coordinates. */
static void loop_closure(int m, const double *x, void *context, double *res, double *jac)
{
    const AssemblyContext *ctx = (const AssemblyContext *)context;
    const double crank_angle = ctx->crank_angle;
    const double gamma_ = ctx->gamma_;
    const double R1 = ctx->R1;
    const double phi = x[0];
    const double S = x[1];
    {
        const double cse_0 = sin(phi);
        const double cse_1 = (1.0/4.0)*(FM_PI*FM_PI)*(gamma_*gamma_);
        const double cse_2 = cse_0*cse_1;
        const double cse_3 = cos(phi);
        const double cse_4 = cse_1*cse_3;
        res[0] = R1*sin(crank_angle) + cse_0 - cse_2;
        res[1] = R1*cos(crank_angle) - R1 + S + cse_3 - cse_4 - 1;
        jac[0] = cse_3 - cse_4;
        jac[1] = 0;
        jac[2] = -cse_0 + cse_2;
        jac[3] = 1;
    }
    (void)m;
}

/* The configuration where the derivatives of psi = Phi_q q' + Phi_u and of eq. 14's
 * A and b are taken (dfdu). */
typedef struct {
    double q[N_Q], qd[N_Q], crank_angle;
    double R1;
    double V;
    double M;
    double mu1;
    double F;
} Configuration;

/* dpsi = sum over positions v of (d psi / d v) t_v: the change of the velocity
 * constraint along the tangent (tq, tu) of the positions. */
static void velocity_constraint_derivative(const void *cfg, const double *tq, double tu, double *dpsi)
{
    const Configuration *c = (const Configuration *)cfg;
    const double gamma_ = c->q[Q_GAMMA];
    const double phi = c->q[Q_PHI];
    const double gamma_d = c->qd[Q_GAMMA];
    const double phi_d = c->qd[Q_PHI];
    const double crank_angle = c->crank_angle;
    const double R1 = c->R1;
    const double t_gamma = tq[Q_GAMMA];
    const double t_phi = tq[Q_PHI];
    const double t_u = tu;
    {
        const double cse_0 = R1*t_u;
        const double cse_1 = (FM_PI*FM_PI);
        const double cse_2 = sin(phi);
        const double cse_3 = cse_1*cse_2;
        const double cse_4 = (1.0/2.0)*gamma_d;
        const double cse_5 = cse_3*cse_4;
        const double cse_6 = cos(phi);
        const double cse_7 = cse_1*cse_6;
        const double cse_8 = (1.0/2.0)*gamma_*phi_d;
        const double cse_9 = cse_4*cse_7;
        const double cse_10 = (1.0/4.0)*(gamma_*gamma_);
        dpsi[0] = -cse_0*sin(crank_angle) + t_gamma*(-cse_5 - cse_7*cse_8) + t_phi*(-cse_9*gamma_ + phi_d*(cse_10*cse_3 - cse_2));
        dpsi[1] = -cse_0*cos(crank_angle) + t_gamma*(cse_3*cse_8 - cse_9) + t_phi*(cse_5*gamma_ + phi_d*(cse_10*cse_7 - cse_6));
    }
}

/* dA = (dA/dv) t_v and db = (db/dv) t_v + (db/dv') t_v': eq. 14's matrix and right side
 * along the tangent (tq, tu, tqd); dA must come zeroed. */
static void system_derivative(const void *cfg, const double *tq, double tu, const double *tqd,
                              double *dA, double *db)
{
    const Configuration *c = (const Configuration *)cfg;
    const double gamma_ = c->q[Q_GAMMA];
    const double phi = c->q[Q_PHI];
    const double gamma_d = c->qd[Q_GAMMA];
    const double phi_d = c->qd[Q_PHI];
    const double crank_angle = c->crank_angle;
    const double R1 = c->R1;
    const double V = c->V;
    const double mu1 = c->mu1;
    const double t_gamma = tq[Q_GAMMA];
    const double t_phi = tq[Q_PHI];
    const double t_u = tu;
    const double t_gamma_d = tqd[Q_GAMMA];
    const double t_phi_d = tqd[Q_PHI];
    {
        const double cse_0 = sin(phi);
        const double cse_1 = (FM_PI*FM_PI);
        const double cse_2 = cse_0*cse_1;
        const double cse_3 = cos(phi);
        const double cse_4 = cse_1*cse_3;
        const double cse_5 = (1.0/2.0)*cse_4;
        const double cse_6 = gamma_*t_phi;
        const double cse_7 = (1.0/2.0)*cse_2*t_gamma + cse_5*cse_6;
        const double cse_8 = (1.0/2.0)*cse_2;
        const double cse_9 = -1.0/2.0*cse_1*cse_3*t_gamma + cse_6*cse_8;
        const double cse_10 = gamma_*t_gamma;
        const double cse_11 = cse_10*cse_5;
        const double cse_12 = (gamma_*gamma_);
        const double cse_13 = (1.0/4.0)*cse_12;
        const double cse_14 = -cse_0 + cse_13*cse_2;
        const double cse_15 = cse_10*cse_8;
        const double cse_16 = cse_13*cse_4 - cse_3;
        const double cse_17 = gamma_*t_phi_d;
        const double cse_18 = (phi_d*phi_d);
        const double cse_19 = (1.0/2.0)*cse_18;
        const double cse_20 = phi - crank_angle;
        const double cse_21 = R1*cos(cse_20);
        const double cse_22 = 2/FM_PI;
        const double cse_23 = cse_21*cse_22;
        const double cse_24 = gamma_*phi_d;
        const double cse_25 = gamma_d*phi_d;
        const double cse_26 = R1*cse_22*gamma_*sin(cse_20) - 1.0/2.0*cse_21;
        const double cse_27 = R1*t_u;
        const double cse_28 = cse_1*gamma_d;
        const double cse_29 = cse_0*cse_28;
        const double cse_30 = cse_19*gamma_;
        const double cse_31 = cse_12*phi_d;
        const double cse_32 = cse_2*cse_25;
        const double cse_33 = (gamma_d*gamma_d);
        dA[3] = cse_7;
        dA[4] = -cse_9;
        dA[6] = cse_10;
        dA[8] = cse_11 - cse_14*t_phi;
        dA[9] = -cse_15 - cse_16*t_phi;
        dA[15] = -cse_7;
        dA[16] = -cse_11 + cse_14*t_phi;
        dA[20] = cse_9;
        dA[21] = cse_15 + cse_16*t_phi;
        db[0] = cse_17*phi_d - cse_23*t_phi + cse_23*t_u - 1.0/2.0*mu1*t_gamma_d + t_gamma*(cse_19 - (1.0/2.0)/(V*V));
        db[1] = -cse_17*gamma_d - cse_24*t_gamma_d + cse_26*t_phi - cse_26*t_u + t_gamma*(-cse_23 - cse_25);
        db[2] = 0;
        db[3] = cse_27*cos(crank_angle) + t_gamma*(cse_1*cse_3*gamma_d*phi_d - cse_2*cse_30) + t_gamma_d*(cse_24*cse_4 + cse_29) + t_phi*(-cse_1*cse_13*cse_18*cse_3 + (1.0/2.0)*cse_1*cse_3*cse_33 + cse_18*cse_3 - cse_32*gamma_) + t_phi_d*(2*cse_0*phi_d + cse_28*cse_3*gamma_ - cse_31*cse_8);
        db[4] = -cse_27*sin(crank_angle) + t_gamma*(-cse_30*cse_4 - cse_32) + t_gamma_d*(cse_1*cse_3*gamma_d - cse_2*cse_24) + t_phi*((1.0/4.0)*cse_0*cse_1*cse_12*cse_18 - cse_0*cse_18 - 1.0/2.0*cse_2*cse_33 - cse_25*cse_4*gamma_) + t_phi_d*(-cse_29*gamma_ + 2*cse_3*phi_d - cse_31*cse_5);
    }
}

int func(integer ndim, const doublereal *u, const integer *icp,
         const doublereal *par, integer ijac,
         doublereal *f, doublereal *dfdu, doublereal *dfdp)
{
    /* AUTO's state: independent coordinates, their speeds, the oscillator */
    const double gamma_ = u[U_GAMMA], gamma_d = u[U_GAMMA_D];
    const double xs = u[U_XS], yc = u[U_YC];
    const double R1 = par[P_R1];
    const double V = par[P_V];
    const double M = par[P_M];
    const double mu1 = par[P_MU1];
    const double F = par[P_F];
    /* crank angle u from the oscillator (xs = sin u, yc = cos u on its circle) */
    const double crank_angle = atan2(xs, yc);
    double q[N_Q], qd[N_Q];
    q[Q_GAMMA] = gamma_; qd[Q_GAMMA] = gamma_d;

    /* ---- step 1a: dependent coordinates by Newton-Raphson on Phi = 0, from the
     *      rigid mechanism's assembly (gamma = 0) ---- */
    AssemblyContext ctx;
    ctx.crank_angle = crank_angle;
    ctx.gamma_ = gamma_;
    ctx.R1 = R1;
    double x[N_CON];
    {
        const double cse_0 = sin(crank_angle);
        x[0] = -asin(R1*cse_0);
        x[1] = -R1*cos(crank_angle) + R1 - sqrt(-(R1*R1)*(cse_0*cse_0) + 1) + 1;
    }
    double work[N_CON * N_CON + N_CON];
    int ipiv_J[N_CON], ipiv_A[N_AUG];
    int status = fm_newton_constraints(N_CON, x, loop_closure, &ctx, work, ipiv_J, NULL);
    if (status != FM_OK)
        return fail("loop-closure Newton-Raphson failed (the mechanism cannot assemble)",
                    status, crank_angle, q, f, ndim, ijac, dfdu);
    for (int j = 0; j < N_CON; ++j) q[N_INDEP + j] = x[j];
    const double phi = q[Q_PHI];

    /* ---- step 1b: dependent velocities from Phi_q q' = -Phi_u ---- */
    double Phi_q[N_CON * N_Q], Phi_u[N_CON];
    for (int k = 0; k < N_CON * N_Q; ++k) Phi_q[k] = 0.0;
    {
        const double cse_0 = (FM_PI*FM_PI);
        const double cse_1 = sin(phi);
        const double cse_2 = cse_0*cse_1;
        const double cse_3 = (1.0/2.0)*gamma_;
        const double cse_4 = cos(phi);
        const double cse_5 = cse_0*cse_4;
        const double cse_6 = (1.0/4.0)*(gamma_*gamma_);
        Phi_q[0] = -cse_2*cse_3;
        Phi_q[1] = cse_4 - cse_5*cse_6;
        Phi_q[3] = -cse_3*cse_5;
        Phi_q[4] = -cse_1 + cse_2*cse_6;
        Phi_q[5] = 1;
        Phi_u[0] = R1*cos(crank_angle);
        Phi_u[1] = -R1*sin(crank_angle);
    }
    double J[N_CON * N_CON], A[N_AUG * N_AUG] = {0.0}, b[N_AUG];
    const FmPartition part = {N_Q, N_INDEP, N_CON, Phi_q, Phi_u, J, ipiv_J, A, ipiv_A};
    status = fm_dependent_velocities(&part, qd);   /* J keeps its LU factors for dfdu */
    if (status != FM_OK)
        return fail("dependent velocities: Phi_q singular (dead point)", status, crank_angle, q, f, ndim, ijac, dfdu);
    const double phi_d = qd[Q_PHI];

    /* ---- step 2: eq. 14 for q'' and Lambda by Gaussian elimination ---- */
    {
        const double cse_0 = 1.0/(FM_PI);
        const double cse_1 = (gamma_*gamma_);
        const double cse_2 = (phi_d*phi_d);
        const double cse_3 = phi - crank_angle;
        const double cse_4 = R1*sin(cse_3);
        const double cse_5 = 2*cse_0;
        const double cse_6 = gamma_*gamma_d*phi_d;
        const double cse_7 = sin(phi);
        const double cse_8 = cse_2*cse_7;
        const double cse_9 = cos(phi);
        const double cse_10 = (FM_PI*FM_PI);
        const double cse_11 = cse_10*cse_9;
        const double cse_12 = cse_10*cse_7;
        const double cse_13 = (1.0/2.0)*(gamma_d*gamma_d);
        const double cse_14 = (1.0/4.0)*cse_1*cse_10;
        const double cse_15 = cse_2*cse_9;
        A[0] = 1.0/2.0;
        A[1] = cse_0;
        A[5] = cse_0;
        A[6] = (1.0/2.0)*cse_1 + 1.0/3.0;
        A[12] = M;
        b[0] = (1.0/2.0)*cse_2*gamma_ - cse_4*cse_5 - 1.0/2.0*gamma_d*mu1 - 1.0/2.0*gamma_/(V*V);
        b[1] = -R1*cse_5*gamma_*cos(cse_3) - 1.0/2.0*cse_4 - cse_6;
        b[2] = F;
        b[3] = R1*sin(crank_angle) + cse_11*cse_6 + cse_12*cse_13 - cse_14*cse_8 + cse_8;
        b[4] = R1*cos(crank_angle) + cse_11*cse_13 - cse_12*cse_6 - cse_14*cse_15 + cse_15;
    }
    fm_augment_constraints(&part, A);               /* the Phi_q blocks of eq. 14 */
    status = fm_gauss_solve(N_AUG, A, b, ipiv_A);   /* A keeps its LU factors, b = z = (q'', Lambda) */
    if (status != FM_OK)
        return fail("eq. 14 matrix singular", status, crank_angle, q, f, ndim, ijac, dfdu);

    /* ---- step 3: the independent derivatives back to AUTO ---- */
    f[U_GAMMA] = gamma_d;
    f[U_GAMMA_D] = b[Q_GAMMA];   /* gamma'' */
    const double r2 = xs * xs + yc * yc;
    f[U_XS] = xs + yc - xs * r2;
    f[U_YC] = -xs + yc - yc * r2;
    (void)ndim; (void)icp; (void)dfdp;   /* JAC=-1: AUTO differentiates in the parameters itself */
    if (ijac == 0)
        return 0;

    /* ---- dfdu (column-major: ARRAY2D(dfdu, i, j) = df_i/du_j, as AUTO's fhn.c) ----
     * Total derivatives through the partition for each w in (q_indep, q_indep', u),
     * by fm_partition_tangent with the LU factors of steps 1b and 2; the crank angle
     * enters through u = atan2(xs, yc). */
    integer dfdu_dim1 = ndim;
    for (int j = 0; j < NDIM_MODEL; ++j)
        for (int i = 0; i < NDIM_MODEL; ++i)
            ARRAY2D(dfdu, i, j) = 0.0;
    Configuration cfg;
    for (int k = 0; k < N_Q; ++k) { cfg.q[k] = q[k]; cfg.qd[k] = qd[k]; }
    cfg.crank_angle = crank_angle;
    cfg.R1 = R1;
    cfg.V = V;
    cfg.M = M;
    cfg.mu1 = mu1;
    cfg.F = F;
    double tangent_work[N_CON + N_AUG * N_AUG];
    for (int w = 0; w < 2 * N_INDEP + 1; ++w) {
        double tq[N_Q] = {0.0}, tqd[N_Q] = {0.0}, tu = 0.0, dz[N_AUG];
        if (w < N_INDEP) tq[w] = 1.0;
        else if (w < 2 * N_INDEP) tqd[w - N_INDEP] = 1.0;
        else tu = 1.0;
        fm_partition_tangent(&part, b, velocity_constraint_derivative, system_derivative, &cfg,
                             tq, tqd, tu, dz, tangent_work);
        for (int k = 0; k < N_INDEP; ++k) {
            const int row = N_INDEP + k;                        /* the row of q_indep[k]'' */
            if (w < 2 * N_INDEP) {
                ARRAY2D(dfdu, row, w) = dz[k];                 /* state order: q_indep, q_indep' */
            } else {
                ARRAY2D(dfdu, row, U_XS) = dz[k] * yc / r2;     /* du/dxs =  yc / r2 */
                ARRAY2D(dfdu, row, U_YC) = -dz[k] * xs / r2;    /* du/dyc = -xs / r2 */
            }
        }
    }
    for (int k = 0; k < N_INDEP; ++k)
        ARRAY2D(dfdu, k, N_INDEP + k) = 1.0;                  /* q_indep' */
    ARRAY2D(dfdu, U_XS, U_XS) = 1.0 - r2 - 2.0 * xs * xs;
    ARRAY2D(dfdu, U_XS, U_YC) = 1.0 - 2.0 * xs * yc;
    ARRAY2D(dfdu, U_YC, U_XS) = -1.0 - 2.0 * xs * yc;
    ARRAY2D(dfdu, U_YC, U_YC) = 1.0 - r2 - 2.0 * yc * yc;
    return 0;
}

/* Start: gamma = 0 is an exact periodic orbit at R1 = 0 (the crank does not move the rod);
 * a homotopy in R1 carries it to the requested crank length.
 * t in [0, 1] is AUTO's scaled time; the crank angle is 2 pi t. */
int stpnt(integer ndim, doublereal t, doublereal *u, doublereal *par)
{
    par[P_R1] = 0.0;
    par[P_V] = 0.1;
    par[P_M] = 2.0;
    par[P_MU1] = 0.085;
    par[P_F] = 0.0;
    par[P_PERIOD] = 2.0 * FM_PI;
    u[U_GAMMA] = 0.0;
    u[U_GAMMA_D] = 0.0;
    u[U_XS] = sin(2.0 * FM_PI * t);
    u[U_YC] = cos(2.0 * FM_PI * t);
    (void)ndim;
    return 0;
}

/* Not used: IPS=2 (periodic orbits) supplies the periodicity conditions itself. */
int bcnd(integer ndim, const doublereal *par, const integer *icp, integer nbc,
         const doublereal *u0, const doublereal *u1, integer ijac,
         doublereal *fb, doublereal *dbc)
{
    (void)ndim; (void)par; (void)icp; (void)nbc; (void)u0; (void)u1; (void)ijac; (void)fb; (void)dbc;
    return 0;
}

/* Not used: no integral conditions beyond AUTO's own phase condition. */
int icnd(integer ndim, const doublereal *par, const integer *icp, integer nint,
         const doublereal *u, const doublereal *uold, const doublereal *udot,
         const doublereal *upold, integer ijac, doublereal *fi, doublereal *dint)
{
    (void)ndim; (void)par; (void)icp; (void)nint; (void)u; (void)uold; (void)udot;
    (void)upold; (void)ijac; (void)fi; (void)dint;
    return 0;
}

/* Not used: no optimization problem. */
int fopt(integer ndim, const doublereal *u, const integer *icp,
         const doublereal *par, integer ijac, doublereal *fs, doublereal *dfdu,
         doublereal *dfdp)
{
    (void)ndim; (void)u; (void)icp; (void)par; (void)ijac; (void)fs; (void)dfdu; (void)dfdp;
    return 0;
}

/* Orbit measures over the mesh (getp takes AUTO's 1-based U index). */
int pvls(integer ndim, const doublereal *u, doublereal *par)
{
    par[P_MAX_GAMMA] = getp("MAX", U_GAMMA + 1, u);
    par[P_MIN_GAMMA] = getp("MIN", U_GAMMA + 1, u);
    par[P_AMPLITUDE] = fmax(par[P_MAX_GAMMA], -par[P_MIN_GAMMA]);
    (void)ndim;
    return 0;
}

