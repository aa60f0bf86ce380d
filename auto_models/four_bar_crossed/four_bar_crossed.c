/* ==========================================================================
 * four_bar_crossed.c -- AUTO-07p user equations for mechanism `four_bar_crossed`
 *
 * GENERATED FILE -- DO NOT EDIT.
 *   generator    : flexmech_auto 0.1.0, flexmech_auto/codegen/auto_c.py
 *   model        : flexmech_auto.mechanisms.four_bar:four_bar(n_modes=1, direction=1, branch='crossed', kinematics='simplified')
 *   content hash : sha256:8987bbc60b3d60975320760d5ba903d6e791d947755e7809f0d3b63638ad8fa7  (of everything below this header)
 *   regenerate   : python -m flexmech_auto generate four_bar_crossed
 * ========================================================================== */
/*
 * Four-bar linkage with a flexible coupler (Beale & Lee 1996, section 4.2, Fig. 7): rigid
 * crank R1 = a1/L at constant speed (counter-clockwise, crank angle u from the ground
 * line), pinned-pinned coupler with one bending mode gamma = mid-span deflection / L and
 * its floating frame from the crank pin A to the follower pin B, foreshortening, the
 * simplified kinetic energy of the slider-crank; rigid follower R3 = a3/L, a slender rod
 * of mass M = m3/(mbar L) pivoted at (R4, 0); crossed assembly (B below the ground line).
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
/* AUTO's own CLUI compiles only this file: four_bar_crossed.auto defines FM_INCLUDE_CSRC so the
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
    P_R1 = 0,                 /* PAR(1): crank length over coupler length */
    P_V = 1,                  /* PAR(2): crank speed over the coupler's first pinned-pinned bending frequency */
    P_M = 2,                  /* PAR(3): follower mass over coupler mass */
    P_MU1 = 3,                /* PAR(4): modal damping coefficient (per modal mass) */
    P_R3 = 4,                 /* PAR(5): follower length over coupler length */
    P_R4 = 5,                 /* PAR(6): ground link (pivot distance) over coupler length */
    P_AMPLITUDE = 6,          /* PAR(7): output, max |gamma| over the orbit */
    P_MAX_GAMMA = 7,          /* PAR(8): output, max gamma over the orbit */
    P_MIN_GAMMA = 8,          /* PAR(9): output, min gamma over the orbit */
    P_PERIOD = 10             /* PAR(11): AUTO's slot for the period of a periodic orbit */
};

/* Generalized coordinates q = (independent, dependent) and multipliers Lambda. */
enum {
    Q_GAMMA = 0,
    Q_PHI2 = 1,
    Q_PHI3 = 2,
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
    double R3;
    double R4;
} AssemblyContext;

/* Phi(q, u) (eq. 5) and its Jacobian with respect to the dependent coordinates,
 * dPhi/dq_dep (row-major, N_CON x N_CON), at x = the dependent coordinates. */
static void loop_closure(int m, const double *x, void *context, double *res, double *jac)
{
    const AssemblyContext *ctx = (const AssemblyContext *)context;
    const double crank_angle = ctx->crank_angle;
    const double gamma_ = ctx->gamma_;
    const double R1 = ctx->R1;
    const double R3 = ctx->R3;
    const double R4 = ctx->R4;
    const double phi2 = x[0];
    const double phi3 = x[1];
    {
        const double cse_0 = R3*cos(phi3);
        const double cse_1 = cos(phi2);
        const double cse_2 = (1.0/4.0)*(FM_PI*FM_PI)*(gamma_*gamma_);
        const double cse_3 = cse_1*cse_2 - cse_1;
        const double cse_4 = sin(phi2);
        const double cse_5 = R3*sin(phi3);
        const double cse_6 = cse_2*cse_4;
        res[0] = R1*cos(crank_angle) - R4 - cse_0 - cse_3;
        res[1] = R1*sin(crank_angle) + cse_4 - cse_5 - cse_6;
        jac[0] = -cse_4 + cse_6;
        jac[1] = cse_5;
        jac[2] = -cse_3;
        jac[3] = -cse_0;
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
    double R3;
    double R4;
} Configuration;

/* dpsi = sum over positions v of (d psi / d v) t_v: the change of the velocity
 * constraint along the tangent (tq, tu) of the positions. */
static void velocity_constraint_derivative(const void *cfg, const double *tq, double tu, double *dpsi)
{
    const Configuration *c = (const Configuration *)cfg;
    const double gamma_ = c->q[Q_GAMMA];
    const double phi2 = c->q[Q_PHI2];
    const double phi3 = c->q[Q_PHI3];
    const double gamma_d = c->qd[Q_GAMMA];
    const double phi2_d = c->qd[Q_PHI2];
    const double phi3_d = c->qd[Q_PHI3];
    const double crank_angle = c->crank_angle;
    const double R1 = c->R1;
    const double R3 = c->R3;
    const double t_gamma = tq[Q_GAMMA];
    const double t_phi2 = tq[Q_PHI2];
    const double t_phi3 = tq[Q_PHI3];
    const double t_u = tu;
    {
        const double cse_0 = R1*t_u;
        const double cse_1 = R3*phi3_d*t_phi3;
        const double cse_2 = (FM_PI*FM_PI);
        const double cse_3 = cos(phi2);
        const double cse_4 = cse_2*cse_3;
        const double cse_5 = (1.0/2.0)*gamma_d;
        const double cse_6 = cse_4*cse_5;
        const double cse_7 = sin(phi2);
        const double cse_8 = cse_2*cse_7;
        const double cse_9 = (1.0/2.0)*gamma_*phi2_d;
        const double cse_10 = cse_5*cse_8;
        const double cse_11 = (1.0/4.0)*(gamma_*gamma_);
        dpsi[0] = -cse_0*cos(crank_angle) + cse_1*cos(phi3) + t_gamma*(-cse_6 + cse_8*cse_9) + t_phi2*(cse_10*gamma_ + phi2_d*(cse_11*cse_4 - cse_3));
        dpsi[1] = -cse_0*sin(crank_angle) + cse_1*sin(phi3) + t_gamma*(-cse_10 - cse_4*cse_9) + t_phi2*(-cse_6*gamma_ + phi2_d*(cse_11*cse_8 - cse_7));
    }
}

/* dA = (dA/dv) t_v and db = (db/dv) t_v + (db/dv') t_v': eq. 14's matrix and right side
 * along the tangent (tq, tu, tqd); dA must come zeroed. */
static void system_derivative(const void *cfg, const double *tq, double tu, const double *tqd,
                              double *dA, double *db)
{
    const Configuration *c = (const Configuration *)cfg;
    const double gamma_ = c->q[Q_GAMMA];
    const double phi2 = c->q[Q_PHI2];
    const double phi3 = c->q[Q_PHI3];
    const double gamma_d = c->qd[Q_GAMMA];
    const double phi2_d = c->qd[Q_PHI2];
    const double phi3_d = c->qd[Q_PHI3];
    const double crank_angle = c->crank_angle;
    const double R1 = c->R1;
    const double V = c->V;
    const double mu1 = c->mu1;
    const double R3 = c->R3;
    const double t_gamma = tq[Q_GAMMA];
    const double t_phi2 = tq[Q_PHI2];
    const double t_phi3 = tq[Q_PHI3];
    const double t_u = tu;
    const double t_gamma_d = tqd[Q_GAMMA];
    const double t_phi2_d = tqd[Q_PHI2];
    const double t_phi3_d = tqd[Q_PHI3];
    {
        const double cse_0 = cos(phi2);
        const double cse_1 = (FM_PI*FM_PI);
        const double cse_2 = sin(phi2);
        const double cse_3 = cse_1*cse_2;
        const double cse_4 = (1.0/2.0)*cse_3;
        const double cse_5 = gamma_*t_phi2;
        const double cse_6 = -1.0/2.0*cse_0*cse_1*t_gamma + cse_4*cse_5;
        const double cse_7 = cse_0*cse_1;
        const double cse_8 = (1.0/2.0)*cse_7;
        const double cse_9 = (1.0/2.0)*cse_3*t_gamma + cse_5*cse_8;
        const double cse_10 = gamma_*t_gamma;
        const double cse_11 = cse_10*cse_4;
        const double cse_12 = (gamma_*gamma_);
        const double cse_13 = (1.0/4.0)*cse_12;
        const double cse_14 = -cse_0 + cse_13*cse_7;
        const double cse_15 = cse_10*cse_8;
        const double cse_16 = cse_13*cse_3 - cse_2;
        const double cse_17 = cos(phi3);
        const double cse_18 = R3*t_phi3;
        const double cse_19 = cse_17*cse_18;
        const double cse_20 = sin(phi3);
        const double cse_21 = cse_18*cse_20;
        const double cse_22 = gamma_*t_phi2_d;
        const double cse_23 = (phi2_d*phi2_d);
        const double cse_24 = (1.0/2.0)*cse_23;
        const double cse_25 = phi2 - crank_angle;
        const double cse_26 = R1*cos(cse_25);
        const double cse_27 = 2/FM_PI;
        const double cse_28 = cse_26*cse_27;
        const double cse_29 = gamma_*phi2_d;
        const double cse_30 = gamma_d*phi2_d;
        const double cse_31 = R1*cse_27*gamma_*sin(cse_25) - 1.0/2.0*cse_26;
        const double cse_32 = R1*t_u;
        const double cse_33 = 2*R3*phi3_d*t_phi3_d;
        const double cse_34 = (phi3_d*phi3_d);
        const double cse_35 = cse_3*cse_30;
        const double cse_36 = cse_24*gamma_;
        const double cse_37 = cse_1*gamma_d;
        const double cse_38 = cse_2*cse_37;
        const double cse_39 = cse_12*phi2_d;
        const double cse_40 = (gamma_d*gamma_d);
        dA[3] = -cse_6;
        dA[4] = cse_9;
        dA[6] = cse_10;
        dA[8] = -cse_11 - cse_14*t_phi2;
        dA[9] = cse_15 - cse_16*t_phi2;
        dA[13] = -cse_19;
        dA[14] = -cse_21;
        dA[15] = cse_6;
        dA[16] = cse_11 + cse_14*t_phi2;
        dA[17] = cse_19;
        dA[20] = -cse_9;
        dA[21] = -cse_15 + cse_16*t_phi2;
        dA[22] = cse_21;
        db[0] = cse_22*phi2_d - cse_28*t_phi2 + cse_28*t_u - 1.0/2.0*mu1*t_gamma_d + t_gamma*(cse_24 - (1.0/2.0)/(V*V));
        db[1] = -cse_22*gamma_d - cse_29*t_gamma_d + cse_31*t_phi2 - cse_31*t_u + t_gamma*(-cse_28 - cse_30);
        db[2] = 0;
        db[3] = -cse_17*cse_33 + cse_21*cse_34 - cse_32*sin(crank_angle) + t_gamma*(-cse_35 - cse_36*cse_7) + t_gamma_d*(cse_0*cse_1*gamma_d - cse_29*cse_3) + t_phi2*((1.0/4.0)*cse_1*cse_12*cse_2*cse_23 - cse_2*cse_23 - 1.0/2.0*cse_3*cse_40 - cse_30*cse_7*gamma_) + t_phi2_d*(2*cse_0*phi2_d - cse_38*gamma_ - cse_39*cse_8);
        db[4] = -cse_19*cse_34 - cse_20*cse_33 + cse_32*cos(crank_angle) + t_gamma*(cse_0*cse_1*gamma_d*phi2_d - cse_3*cse_36) + t_gamma_d*(cse_29*cse_7 + cse_38) + t_phi2*(-cse_0*cse_1*cse_13*cse_23 + (1.0/2.0)*cse_0*cse_1*cse_40 + cse_0*cse_23 - cse_35*gamma_) + t_phi2_d*(cse_0*cse_37*gamma_ + 2*cse_2*phi2_d - cse_39*cse_4);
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
    const double R3 = par[P_R3];
    const double R4 = par[P_R4];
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
    ctx.R3 = R3;
    ctx.R4 = R4;
    double x[N_CON];
    {
        const double cse_0 = R1*cos(crank_angle);
        const double cse_1 = atan2(-R1*sin(crank_angle), R4 - cse_0);
        const double cse_2 = (R3*R3);
        const double cse_3 = (R1*R1) + (R4*R4) - 2*R4*cse_0;
        const double cse_4 = (1.0/2.0)/sqrt(cse_3);
        x[0] = cse_1 - acos(cse_4*(-cse_2 + cse_3 + 1));
        x[1] = cse_1 + acos(cse_4*(cse_2 + cse_3 - 1)/R3) - FM_PI;
    }
    double work[N_CON * N_CON + N_CON];
    int ipiv_J[N_CON], ipiv_A[N_AUG];
    int status = fm_newton_constraints(N_CON, x, loop_closure, &ctx, work, ipiv_J, NULL);
    if (status != FM_OK)
        return fail("loop-closure Newton-Raphson failed (the mechanism cannot assemble)",
                    status, crank_angle, q, f, ndim, ijac, dfdu);
    for (int j = 0; j < N_CON; ++j) q[N_INDEP + j] = x[j];
    const double phi2 = q[Q_PHI2];
    const double phi3 = q[Q_PHI3];

    /* ---- step 1b: dependent velocities from Phi_q q' = -Phi_u ---- */
    double Phi_q[N_CON * N_Q], Phi_u[N_CON];
    for (int k = 0; k < N_CON * N_Q; ++k) Phi_q[k] = 0.0;
    {
        const double cse_0 = (FM_PI*FM_PI);
        const double cse_1 = cos(phi2);
        const double cse_2 = cse_0*cse_1;
        const double cse_3 = (1.0/2.0)*gamma_;
        const double cse_4 = sin(phi2);
        const double cse_5 = cse_0*cse_4;
        const double cse_6 = (1.0/4.0)*(gamma_*gamma_);
        Phi_q[0] = -cse_2*cse_3;
        Phi_q[1] = -cse_4 + cse_5*cse_6;
        Phi_q[2] = R3*sin(phi3);
        Phi_q[3] = -cse_3*cse_5;
        Phi_q[4] = cse_1 - cse_2*cse_6;
        Phi_q[5] = -R3*cos(phi3);
        Phi_u[0] = -R1*sin(crank_angle);
        Phi_u[1] = R1*cos(crank_angle);
    }
    double J[N_CON * N_CON], A[N_AUG * N_AUG] = {0.0}, b[N_AUG];
    const FmPartition part = {N_Q, N_INDEP, N_CON, Phi_q, Phi_u, J, ipiv_J, A, ipiv_A};
    status = fm_dependent_velocities(&part, qd);   /* J keeps its LU factors for dfdu */
    if (status != FM_OK)
        return fail("dependent velocities: Phi_q singular (dead point)", status, crank_angle, q, f, ndim, ijac, dfdu);
    const double phi2_d = qd[Q_PHI2];
    const double phi3_d = qd[Q_PHI3];

    /* ---- step 2: eq. 14 for q'' and Lambda by Gaussian elimination ---- */
    {
        const double cse_0 = 1.0/(FM_PI);
        const double cse_1 = (gamma_*gamma_);
        const double cse_2 = (phi2_d*phi2_d);
        const double cse_3 = phi2 - crank_angle;
        const double cse_4 = R1*sin(cse_3);
        const double cse_5 = 2*cse_0;
        const double cse_6 = gamma_*gamma_d*phi2_d;
        const double cse_7 = cos(phi2);
        const double cse_8 = cse_2*cse_7;
        const double cse_9 = R3*(phi3_d*phi3_d);
        const double cse_10 = (FM_PI*FM_PI);
        const double cse_11 = cse_10*cse_7;
        const double cse_12 = (1.0/2.0)*(gamma_d*gamma_d);
        const double cse_13 = sin(phi2);
        const double cse_14 = cse_10*cse_13;
        const double cse_15 = (1.0/4.0)*cse_1*cse_10;
        const double cse_16 = cse_13*cse_2;
        A[0] = 1.0/2.0;
        A[1] = cse_0;
        A[5] = cse_0;
        A[6] = (1.0/2.0)*cse_1 + 1.0/3.0;
        A[12] = (1.0/3.0)*M*(R3*R3);
        b[0] = (1.0/2.0)*cse_2*gamma_ - cse_4*cse_5 - 1.0/2.0*gamma_d*mu1 - 1.0/2.0*gamma_/(V*V);
        b[1] = -R1*cse_5*gamma_*cos(cse_3) - 1.0/2.0*cse_4 - cse_6;
        b[2] = 0;
        b[3] = R1*cos(crank_angle) + cse_11*cse_12 - cse_14*cse_6 - cse_15*cse_8 + cse_8 - cse_9*cos(phi3);
        b[4] = R1*sin(crank_angle) + cse_11*cse_6 + cse_12*cse_14 - cse_15*cse_16 + cse_16 - cse_9*sin(phi3);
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
    cfg.R3 = R3;
    cfg.R4 = R4;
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

/* Start: gamma = 0 with the linkage at rest is an exact periodic orbit at R1 = 0;
 * a homotopy in R1 carries it to the requested crank length.
 * t in [0, 1] is AUTO's scaled time; the crank angle is 2 pi t. */
int stpnt(integer ndim, doublereal t, doublereal *u, doublereal *par)
{
    par[P_R1] = 0.0;
    par[P_V] = 0.1;
    par[P_M] = 2.0;
    par[P_MU1] = 0.01;
    par[P_R3] = 0.7;
    par[P_R4] = 0.9;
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

