/* ==========================================================================
 * fm_linalg.c -- dense Gaussian elimination with partial pivoting
 *
 * Used by generated FUNCs for the augmented (n+m) x (n+m) system
 * [[M, -A^T], [A, 0]] and by fm_newton.c for the constraint Jacobian.  These
 * systems are small (tens of unknowns), so a plain right-looking LU is the
 * right tool; no blocking, no BLAS.  The saddle-point matrix has a zero
 * diagonal block, so pivoting is not optional.
 *
 * All matrices ROW-MAJOR, a[i*n + j] (see fm_support.h; AUTO's dfdu is
 * column-major).  Reference: Golub & Van Loan, Matrix Computations,
 * 4th ed., Alg. 3.4.1 (LU with partial pivoting) and Sec. 3.3 (error bound
 * behind the singularity threshold).
 * ========================================================================== */
#include <float.h>
#include <math.h>

#include "fm_support.h"

int fm_lu_factor(int n, double *a, int *ipiv)
{
    double amax = 0.0;
    for (int i = 0; i < n * n; ++i) {
        if (!isfinite(a[i]))
            return FM_NOT_FINITE;   /* a NaN would otherwise pose as a "singular" pivot */
        if (fabs(a[i]) > amax)
            amax = fabs(a[i]);
    }
    /* Pivots below the rounding level of elimination, ~n*eps*max|a|, carry
     * no information (fm_support.h).  Computed once from the input so the
     * test does not drift as the active submatrix shrinks. */
    const double tiny = (double)n * DBL_EPSILON * amax;

    for (int k = 0; k < n; ++k) {
        /* partial pivoting: largest |a_ik| on or below the diagonal */
        int p = k;
        double pmax = fabs(a[k * n + k]);
        for (int i = k + 1; i < n; ++i) {
            const double v = fabs(a[i * n + k]);
            if (v > pmax) {
                pmax = v;
                p = i;
            }
        }
        ipiv[k] = p;
        if (pmax == 0.0 || pmax < tiny)
            return FM_SINGULAR;
        if (p != k) {
            for (int j = 0; j < n; ++j) {
                const double t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
        }
        /* eliminate below the pivot; multipliers stored in place of the zeros (L) */
        const double inv_pivot = 1.0 / a[k * n + k];
        for (int i = k + 1; i < n; ++i) {
            const double l_ik = a[i * n + k] * inv_pivot;
            a[i * n + k] = l_ik;
            if (l_ik != 0.0) {
                for (int j = k + 1; j < n; ++j)
                    a[i * n + j] -= l_ik * a[k * n + j];
            }
        }
    }
    return FM_OK;
}

void fm_lu_solve(int n, const double *lu, const int *ipiv, double *b)
{
    /* apply P in the order the swaps were made */
    for (int k = 0; k < n; ++k) {
        const int p = ipiv[k];
        if (p != k) {
            const double t = b[k];
            b[k] = b[p];
            b[p] = t;
        }
    }
    /* forward substitution, L y = P b (L has a unit diagonal) */
    for (int i = 1; i < n; ++i) {
        double s = b[i];
        for (int j = 0; j < i; ++j)
            s -= lu[i * n + j] * b[j];
        b[i] = s;
    }
    /* back substitution, U x = y */
    for (int i = n - 1; i >= 0; --i) {
        double s = b[i];
        for (int j = i + 1; j < n; ++j)
            s -= lu[i * n + j] * b[j];
        b[i] = s / lu[i * n + i];
    }
}

int fm_gauss_solve(int n, double *a, double *b, int *ipiv)
{
    for (int i = 0; i < n; ++i) {
        if (!isfinite(b[i]))
            return FM_NOT_FINITE;
    }
    const int status = fm_lu_factor(n, a, ipiv);
    if (status != FM_OK)
        return status;
    fm_lu_solve(n, a, ipiv, b);
    /* The pivot test bounds |1/pivot| but not the growth of x: a nearly
     * singular system can still overflow.  Say so rather than return Inf. */
    for (int i = 0; i < n; ++i) {
        if (!isfinite(b[i]))
            return FM_NOT_FINITE;
    }
    return FM_OK;
}
