/* ==========================================================================
 * fm_partition.c -- the model-independent steps of generalized-coordinate
 * partitioning (Beale & Lee 1996, section 3), shared by every generated FUNC.
 *
 * The generated file evaluates the model's expressions (Phi_q, Phi_u, M, Q, g
 * and their directional derivatives); the linear algebra that only depends on
 * the sizes lives here.  Coordinates are ordered q = (q_indep, q_dep); all
 * matrices are row-major (fm_support.h).
 * ========================================================================== */
#include "fm_support.h"

/* Step 1b: J = Phi_q[:, dep] and J qd_dep = -(Phi_u + Phi_q[:, indep] qd_indep).
 * On FM_OK, p->J holds the LU factors of J (with p->ipiv_J) for the tangents. */
int fm_dependent_velocities(const FmPartition *p, double *qd)
{
    const int nq = p->n_q, ni = p->n_indep, m = p->m;
    double *v = qd + ni;
    for (int i = 0; i < m; ++i) {
        v[i] = -p->Phi_u[i];
        for (int k = 0; k < ni; ++k) v[i] -= p->Phi_q[i * nq + k] * qd[k];
        for (int j = 0; j < m; ++j) p->J[i * m + j] = p->Phi_q[i * nq + ni + j];
    }
    return fm_gauss_solve(m, p->J, v, p->ipiv_J);
}

/* Step 2: the constraint blocks of eq. 14's matrix,
 *     [ M      -Phi_q^T ]
 *     [ Phi_q   0       ],  (n_q + m) square; the M block is the caller's. */
void fm_augment_constraints(const FmPartition *p, double *A)
{
    const int nq = p->n_q, m = p->m, na = nq + m;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < nq; ++j) {
            A[(nq + i) * na + j] = p->Phi_q[i * nq + j];     /* Phi_q q'' = g          */
            A[j * na + nq + i] = -p->Phi_q[i * nq + j];      /* M q'' - Phi_q^T Lambda */
        }
}

/* The derivative of z = (q'', Lambda) along a tangent of the independent
 * coordinates, their speeds and the crank angle (tq[0..n_indep), tqd[0..n_indep),
 * tu given; tq and tqd are completed with the dependent parts):
 *   dq_dep   = -J^-1 (Phi_q,indep dq_indep + Phi_u du),
 *   dq_dep'  = -J^-1 (dpsi + Phi_q,indep dq_indep'),       psi = Phi_q q' + Phi_u = 0,
 *   dz       =  A^-1 (db - dA z),
 * with the LU factors of J and A left by steps 1b and 2.  work: m + (n_q+m)^2 doubles. */
void fm_partition_tangent(const FmPartition *p, const double *z, fm_dpsi_fn dpsi, fm_dsys_fn dsys,
                          const void *cfg, double *tq, double *tqd, double tu, double *dz, double *work)
{
    const int nq = p->n_q, ni = p->n_indep, m = p->m, na = nq + m;
    double *r = work, *dA = work + m;
    for (int i = 0; i < m; ++i) {
        r[i] = -p->Phi_u[i] * tu;
        for (int k = 0; k < ni; ++k) r[i] -= p->Phi_q[i * nq + k] * tq[k];
    }
    fm_lu_solve(m, p->J, p->ipiv_J, r);
    for (int j = 0; j < m; ++j) tq[ni + j] = r[j];
    dpsi(cfg, tq, tu, r);
    for (int i = 0; i < m; ++i) {
        r[i] = -r[i];
        for (int k = 0; k < ni; ++k) r[i] -= p->Phi_q[i * nq + k] * tqd[k];
    }
    fm_lu_solve(m, p->J, p->ipiv_J, r);
    for (int j = 0; j < m; ++j) tqd[ni + j] = r[j];
    for (int k = 0; k < na * na; ++k) dA[k] = 0.0;
    dsys(cfg, tq, tu, tqd, dA, dz);
    for (int i = 0; i < na; ++i)
        for (int j = 0; j < na; ++j) dz[i] -= dA[i * na + j] * z[j];
    fm_lu_solve(na, p->A, p->ipiv_A, dz);
}
