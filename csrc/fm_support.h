/* ==========================================================================
 * fm_support.h -- hand-written C support linked into every generated model
 *
 * Declarations and the storage-order contract for csrc/fm_linalg.c (dense
 * LU with partial pivoting) and csrc/fm_newton.c (Newton-Raphson on the
 * holonomic constraints; also fm_report_failure and fm_status_name), and
 * what every generated model shares: FM_PI and, at the end, FUNC's failure
 * answer fail().  Generated AUTO-07p user files include this header; their
 * FUNC does generalized-coordinate partitioning (Beale & Lee 1996):
 *
 *   1. solve the holonomic constraints  Phi(q_dep; q_indep, t, p) = 0  for
 *      the dependent coordinates with fm_newton_constraints();
 *   2. solve the augmented system for accelerations and multipliers,
 *          [ M(q)   -A(q)^T ] [ q''    ]   [ F(q, q', t, p) ]
 *          [ A(q)    0      ] [ lambda ] = [ gamma(q, q')   ]
 *      with fm_gauss_solve()  (A = dPhi/dq; n + m unknowns).
 *
 * STORAGE ORDER: every matrix passed to an fm_ routine is ROW-MAJOR,
 *   a[i*n + j] = A(i, j),  0-based,
 * as the generated code writes M, A and the constraint Jacobian.  This is
 * the OPPOSITE of AUTO's own dfdu/dfdp, which are column-major Fortran
 * arrays (ARRAY2D(dfdu, i, j) = dfdu[i + j*ndim]); never hand AUTO's dfdu to
 * an fm_ routine, and never write an fm_ matrix into dfdu without
 * transposing through ARRAY2D.
 *
 * No static mutable state except the "already reported" flag of
 * fm_report_failure(); the caller provides all workspace, so the routines are
 * re-entrant.  That matters: AUTO calls FUNC from OpenMP threads
 * (src/bvp.f90, STUPBV: `!$OMP DO ... CALL FUNI`).
 *
 * Non-finite detection uses C99 isfinite(): do not compile with
 * -ffast-math (or -ffinite-math-only), which lets the compiler assume it
 * is always true.
 *
 * C99.  Must compile warning-free with
 *   cc -std=c99 -O2 -Wall -Wextra -pedantic -c fm_linalg.c fm_newton.c
 * ========================================================================== */
#ifndef FM_SUPPORT_H
#define FM_SUPPORT_H

/* pi and 2*pi to more digits than a double holds; M_PI is POSIX, not C99.
 * The generated models print SymPy's pi as FM_PI (codegen/printer.py). */
#ifndef FM_PI
#define FM_PI 3.14159265358979323846264338327950288
#endif
#define FM_TWO_PI 6.283185307179586476925286766559

/* Constraint Newton accepts a configuration as assembled when
 *   max_i |Phi_i(x)| <= FM_NEWTON_TOL                              (residual)
 * and the Newton step computed there satisfies
 *   max_i |dx_i| <= FM_NEWTON_STEP_TOL * (1 + max_i |x_i|)          (step).
 *
 * FM_NEWTON_TOL is ABSOLUTE, in the units of Phi.  The generated constraints
 * are non-dimensional (lengths scaled by the reference link length, as in
 * the paper's l = 1 - pi^2 gamma^2 / 4), so the terms of Phi are O(1) and
 * rounding in evaluating Phi is ~1e-16.  1e-12 is ~4500 ulps of 1.0: always
 * reachable in the presence of rounding, even for terms up to ~1e3, yet far
 * below any geometric error that matters.
 *
 * The step test guards against accepting a point whose residual is small
 * but whose position is ill-determined (near a dead point J^-1 is large).
 * With quadratic convergence the accepted step is ~|J^-1| * 1e-12 or, one
 * evaluation later, at rounding level, so 1e-10 costs at most one extra
 * evaluation; it fails only where rounding in Phi (~1e-16) alone moves x by
 * more than 1e-10, i.e. |J^-1| >~ 1e6, next to a dead point, where the
 * partition is unreliable anyway.  When both tests pass, the final step is
 * still applied, which puts x at rounding level under quadratic convergence.
 *
 * Why so tight: AUTO differentiates FUNC by central differences with
 * increment EP = 1d-7 * (1 + max|u|)  (HMACH in src/periodic.f90,
 * src/equilibrium.f90, src/interfaces.f90), so noise e in q_dep becomes an
 * error ~e / (2 EP) in AUTO's Jacobian: q_dep must be far more accurate
 * than EP, not merely than the plot resolution.
 *
 * Limitation: AT a dead point the root is double, Phi ~ e^2, and Phi rounds
 * to 0 once the error e < sqrt(DBL_EPSILON) ~ 1e-8; no residual or step test
 * can do better, so FM_OK may be returned with an error ~1e-8 there.  Only a
 * pivot at rounding level (fm_lu_factor) yields FM_SINGULAR. */
#define FM_NEWTON_TOL      1e-12
#define FM_NEWTON_STEP_TOL 1e-10

/* Jacobian evaluations (= LU factorizations) before the constraint Newton
 * gives up with FM_NO_CONVERGENCE.  From a guess within the basin, Newton
 * converges quadratically in 3-5 evaluations (1e-3 -> 1e-6 -> 1e-12 -> 1e-16);
 * 20 leaves room for a poor initial guess, while bounding the cost of each
 * FUNC call when the mechanism cannot assemble and the iterates wander. */
#define FM_NEWTON_MAXITER 20

/* Status codes returned by the fm_ routines (see fm_status_name()). */
enum {
    FM_OK             = 0,  /* success                                          */
    FM_SINGULAR       = 1,  /* matrix singular to working precision (see below)  */
    FM_NO_CONVERGENCE = 2,  /* Newton used FM_NEWTON_MAXITER evaluations         */
    FM_NOT_FINITE     = 3   /* NaN or Inf met in an input, Phi, J or a result    */
};

/* Dense LU factorization with partial (row) pivoting, in place.
 *
 *   a    : n x n, ROW-MAJOR a[i*n + j]; overwritten by L (unit lower, below
 *          the diagonal) and U (on and above it), so that P A = L U.
 *   ipiv : n ints of workspace; on return ipiv[k] is the row swapped with
 *          row k at elimination step k (LAPACK convention, 0-based).
 *
 * Returns FM_OK, FM_NOT_FINITE if a has a NaN/Inf entry, or FM_SINGULAR if
 * some pivot p (the largest |entry| in its column, after pivoting) satisfies
 *   p == 0   or   |p| < n * DBL_EPSILON * max_ij |a_ij|   (max over the input).
 * Elimination perturbs the entries by about n * DBL_EPSILON * max|a|, so a
 * pivot below that is indistinguishable from zero: the matrix is singular to
 * working precision and x would be rounding noise.  This is a cheap
 * scale-invariant test, not a condition estimate: an ill-conditioned but
 * numerically nonsingular matrix passes.  On FM_SINGULAR, a is partly
 * factored and must not be passed to fm_lu_solve. */
int fm_lu_factor(int n, double *a, int *ipiv);

/* Solve A x = b using lu, ipiv from a successful fm_lu_factor();
 * b (n doubles) is overwritten by x.  Does not check finiteness. */
void fm_lu_solve(int n, const double *lu, const int *ipiv, double *b);

/* Factor + solve  A x = b  (a ROW-MAJOR, overwritten by its LU factors;
 * b overwritten by x; ipiv n ints of workspace).  Returns FM_OK,
 * FM_SINGULAR (as fm_lu_factor), or FM_NOT_FINITE if a or b holds a NaN/Inf
 * or the computed x overflowed. */
int fm_gauss_solve(int n, double *a, double *b, int *ipiv);

/* Holonomic-constraint callback.  Given the m dependent coordinates x, fill
 *   phi[m]   : Phi(x)
 *   jac[m*m] : dPhi/dx, ROW-MAJOR: jac[i*m + j] = dPhi_i / dx_j.
 * ctx carries everything else Phi depends on (independent coordinates,
 * time, parameters); the callback must not keep state between calls. */
typedef void (*fm_constraint_fn)(int m, const double *x, void *ctx,
                                 double *phi, double *jac);

/* Newton-Raphson on Phi(x) = 0, starting from the guess in x[m]; x is
 * overwritten by the solution.
 *
 *   work       : m*m + m doubles (Jacobian, then residual/step)
 *   ipiv       : m ints
 *   iterations : if not NULL, receives the number of Phi/J evaluations used
 *                (each one LU factorization), also on failure.
 *
 * Converged (FM_OK) when, at the current x, max|Phi| <= FM_NEWTON_TOL and the
 * Newton step dx = -J^-1 Phi has max|dx| <= FM_NEWTON_STEP_TOL*(1 + max|x|);
 * that final step is applied before returning (see FM_NEWTON_TOL).
 * Returns
 *   FM_SINGULAR       J singular (fm_lu_factor criterion): the mechanism is
 *                     at a dead point / cannot assemble near this guess;
 *   FM_NO_CONVERGENCE FM_NEWTON_MAXITER evaluations without convergence
 *                     (typically: the loop cannot close for these parameters);
 *   FM_NOT_FINITE     NaN/Inf in the initial x, in Phi or J, or in a step.
 * On any status but FM_OK, x holds the last iterate and must not be used.
 * An FM_OK solution is always finite.  m <= 0 returns FM_OK at once. */
int fm_newton_constraints(int m, double *x, fm_constraint_fn fn, void *ctx,
                          double *work, int *ipiv, int *iterations);

/* Print one line on stderr,
 *   "flexmech: <what> <detail> (further failures are not reported)"
 * e.g. what = "constraint Newton did not converge (mechanism cannot assemble)",
 *      detail = "at u=..., gamma=...".
 * Either argument may be NULL.  Only the FIRST call in the process prints:
 * AUTO calls FUNC thousands of times and ignores its return value
 * (src/user_c.c), so a failing model would otherwise flood the log.  The
 * "already reported" flag is the only static mutable state in csrc/; with
 * GCC/Clang it is set atomically, so OpenMP threads print at most once. */
void fm_report_failure(const char *what, const char *detail);

/* The enum identifier of a status ("FM_OK", "FM_SINGULAR", ...), or
 * "FM_UNKNOWN_STATUS"; a static string, never NULL. */
const char *fm_status_name(int status);


/* ---- fm_partition.c: the size-only steps of the partitioning (section 3) ----
 * q = (q_indep, q_dep); Phi_q is m x n_q, row-major; J (m x m) and A
 * ((n_q+m) square) receive LU factors, kept for fm_partition_tangent. */
typedef struct {
    int n_q, n_indep, m;          /* coordinates, independent ones, constraints  */
    const double *Phi_q;          /* dPhi/dq, m x n_q                             */
    const double *Phi_u;          /* dPhi/du (crank angle), m                     */
    double *J;  int *ipiv_J;      /* Phi_q[:, dep] -> its LU factors              */
    double *A;  int *ipiv_A;      /* eq. 14's matrix -> its LU factors (caller)   */
} FmPartition;
/* Directional derivatives supplied by the generated model (cfg is its own). */
typedef void (*fm_dpsi_fn)(const void *cfg, const double *tq, double tu, double *dpsi);
typedef void (*fm_dsys_fn)(const void *cfg, const double *tq, double tu, const double *tqd,
                           double *dA, double *db);
int fm_dependent_velocities(const FmPartition *p, double *qd);
void fm_augment_constraints(const FmPartition *p, double *A);
void fm_partition_tangent(const FmPartition *p, const double *z, fm_dpsi_fn dpsi, fm_dsys_fn dsys,
                          const void *cfg, double *tq, double *tqd, double tu, double *dz, double *work);


/* ---- fail(): FUNC's answer when a partition step fails ------------------------
 * For the generated models only: defined where AUTO's auto_f2c.h came first
 * (F2C_INCLUDE; its doublereal and integer), never in the library files above.
 *
 * Report the failure once (fm_report_failure), and answer AUTO with a huge
 * finite residual.  AUTO ignores FUNC's return value, and NaN would defeat its
 * convergence tests (it goes on writing NaN points); a residual of
 * FM_FAILED_RESIDUAL makes its Newton iteration fail to converge, so AUTO
 * halves the step from the last good orbit, as for any hard step.
 *
 *   what    : the step that failed;  status : its fm_ status;
 *   q_indep : the independent coordinates (U(1) first) where it failed;
 *   f       : AUTO's ndim right-hand sides, all set to FM_FAILED_RESIDUAL;
 *   dfdu    : zeroed (ndim x ndim) when AUTO asked for it (ijac != 0).
 * Returns 1, FUNC's "failed" (which AUTO ignores). */
#ifdef F2C_INCLUDE
#include <stdio.h>

#define FM_FAILED_RESIDUAL 1e20

static inline int fail(const char *what, int status, double crank_angle, const double *q_indep,
                       doublereal *f, integer ndim, integer ijac, doublereal *dfdu)
{
    char detail[160];
    snprintf(detail, sizeof detail, "%s at crank angle u = %.6g, U(1) = %.6g",
             fm_status_name(status), crank_angle, q_indep[0]);
    fm_report_failure(what, detail);
    for (int i = 0; i < ndim; ++i) f[i] = FM_FAILED_RESIDUAL;
    if (ijac != 0)            /* AUTO reads dfdu whenever it asked for it: leave no garbage */
        for (int k = 0; k < ndim * ndim; ++k) dfdu[k] = 0.0;
    return 1;
}
#endif /* F2C_INCLUDE */

#endif /* FM_SUPPORT_H */
