/* SPDX-License-Identifier: MIT */
/*
 * lwlr.c - locally weighted linear regression (Atkeson, Moore and Schaal 1997), the paper's
 * section 2.5 map from step parameters to the mixing weights and means of an action.
 *
 * In the scaled coordinates z_i = D (x_i - q) of the samples around a query q (each input
 * divided by its standard deviation in the data), a query solves
 *
 *     min over b0, b   sum_i w_i (y_i - b0 - b^T z_i)^2 + ridge W |b|^2,
 *     w_i = exp(-|z_i|^2 / (2 h^2)),  W = sum_i w_i,
 *
 * and answers y(q) = b0 (the fit at z = 0). The intercept is not penalized, so centring at
 * the weighted mean z_bar decouples it: with C = sum_i w_i (z_i - z_bar)(z_i - z_bar)^T / W
 * and v = (C + ridge I)^-1 z_bar, the answer is the "equivalent kernel" sum
 *
 *     y(q) = sum_i e_i y_i,  e_i = (w_i / W) (1 - v^T (z_i - z_bar)),
 *
 * one d_in x d_in Cholesky solve per query whatever d_out is, then O(n d_out). The weights
 * are taken relative to the nearest sample's (which changes neither the fit nor, because
 * the ridge scales with W, the ridge's effect), so no query underflows every weight: far
 * from the data the fit degrades to the nearest neighbourhood's linear fit, and where a
 * single sample carries the weight, to its value. The ridge is in units of the inputs'
 * variance: a direction in which the neighbourhood's weighted spread is below about
 * sqrt(ridge) standard deviations determines no slope, and the fit across it is the
 * weighted mean; elsewhere it shrinks slopes by a relative ridge / spread^2.
 *
 * Threads: fitting runs on the caller's thread; evaluation only reads the model, allocates
 * nothing, and may run from any number of threads at once.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "lwlr.h"
#include "private.h"

/*
 * Default bandwidths, in units of each input's standard deviation: sqrt(2) steps from a
 * tenth of the spread (a neighbourhood of a few samples in the densest data sets) to a
 * dozen spreads (a global linear fit).
 */
static const double default_bandwidths[] = {
    0.1, 0.1414213562373095, 0.2,  0.2828427124746190, 0.4, 0.5656854249492380,
    0.8, 1.1313708498984760, 1.6,  2.2627416997969521, 3.2, 4.5254833995939041,
    6.4, 9.0509667991878082, 12.8,
};

/* Slope penalty in units of the inputs' variance, relative to the total weight. */
#define DEFAULT_RIDGE 1e-10

/*
 * Bandwidths whose LOO error is within LOO_TIE of the best (relatively), or within
 * LOO_FLOOR of the largest output (rounding), count as ties and the widest of them wins: exactly
 * linear data gets the global fit instead of a pick by rounding noise.
 */
#define LOO_TIE 1e-6
#define LOO_FLOOR 1e-9

/* In-place Cholesky of the d x d symmetric positive definite a (row-major, lower half used),
 * then the solution of a v = b into b. Returns false if a is not numerically definite. */
static bool
cholesky_solve(double *a, size_t d, double *b)
{
    for (size_t j = 0; j < d; j++) {
        double s = a[j * d + j];
        for (size_t k = 0; k < j; k++)
            s -= a[j * d + k] * a[j * d + k];
        if (!(s > 0.0) || !isfinite(s))
            return false;
        double l = sqrt(s);
        a[j * d + j] = l;
        for (size_t i = j + 1; i < d; i++) {
            double t = a[i * d + j];
            for (size_t k = 0; k < j; k++)
                t -= a[i * d + k] * a[j * d + k];
            a[i * d + j] = t / l;
        }
    }
    for (size_t i = 0; i < d; i++) {
        double t = b[i];
        for (size_t k = 0; k < i; k++)
            t -= a[i * d + k] * b[k];
        b[i] = t / a[i * d + i];
    }
    for (size_t i = d; i-- > 0;) {
        double t = b[i];
        for (size_t k = i + 1; k < d; k++)
            t -= a[k * d + i] * b[k];
        b[i] = t / a[i * d + i];
    }
    return true;
}

/*
 * dz = D (x_i - x_near) and |z_i|^2 - |z_near|^2 = dz^T (2 z_near + dz), the difference of
 * squared distances from q expanded so that it keeps its precision however far q is
 * (z = D (x - q)).
 */
static double
offset_from_nearest(const struct prim__lwlr *m, size_t i, size_t near, const double *z_near,
                    double *dz)
{
    double t = 0.0;
    for (size_t k = 0; k < m->d_in; k++) {
        dz[k] = (m->x[i * m->d_in + k] - m->x[near * m->d_in + k]) * m->scale[k];
        t += dz[k] * (2.0 * z_near[k] + dz[k]);
    }
    return t;
}

/* The weight of sample i relative to the nearest one's, which is 1. */
static double
relative_weight(const struct prim__lwlr *m, size_t i, size_t near, const double *z_near, double *dz)
{
    /* t >= 0 since near is the nearest; the clamp only removes rounding. */
    double t = fmax(offset_from_nearest(m, i, near, z_near, dz), 0.0);
    return exp(-t / (2.0 * m->bandwidth * m->bandwidth));
}

/* e_i, the weight of y_i in y(q). */
static double
equivalent_kernel(const struct prim__lwlr *m, size_t i, size_t near, const double *z_near,
                  const double *mean, const double *v, double weight_sum)
{
    double dz[PRIM__LWLR_MAX_IN];
    double w = relative_weight(m, i, near, z_near, dz) / weight_sum;
    double proj = 0.0;
    for (size_t k = 0; k < m->d_in; k++)
        proj += v[k] * (dz[k] - mean[k]);
    return w * (1.0 - proj);
}

static void
set_nearest(const struct prim__lwlr *m, size_t near, const double *q, double *z_near)
{
    for (size_t k = 0; k < m->d_in; k++)
        z_near[k] = (m->x[near * m->d_in + k] - q[k]) * m->scale[k];
}

/*
 * The fit at q from every sample except `skip` (n for none; the leave-one-out of fitting).
 * Writes y_out only on success.
 */
static int
eval_skipping(const struct prim__lwlr *m, const double *q, size_t skip, double *y_out)
{
    const size_t d = m->d_in;

    /*
     * The nearest sample, whose weight is 1: offsets from it stay of the order of the data's
     * spread however far q is, and no query underflows every weight.
     */
    double z_near[PRIM__LWLR_MAX_IN], dz[PRIM__LWLR_MAX_IN];
    size_t near = skip == 0 ? 1 : 0;
    if (near >= m->n)
        return PRIM_ENUMERIC;
    set_nearest(m, near, q, z_near);
    for (size_t i = near + 1; i < m->n; i++) {
        if (i != skip && offset_from_nearest(m, i, near, z_near, dz) < 0.0) {
            near = i;
            set_nearest(m, near, q, z_near);
        }
    }
    for (size_t k = 0; k < d; k++) {
        if (!isfinite(z_near[k]))
            return PRIM_ENUMERIC;
    }

    /* W and the weighted mean offset from the nearest sample. */
    double weight_sum = 0.0, mean[PRIM__LWLR_MAX_IN] = {0};
    for (size_t i = 0; i < m->n; i++) {
        if (i == skip)
            continue;
        double w = relative_weight(m, i, near, z_near, dz);
        weight_sum += w;
        for (size_t k = 0; k < d; k++)
            mean[k] += w * dz[k];
    }
    if (!(weight_sum >= 1.0) || !isfinite(weight_sum))
        return PRIM_ENUMERIC;
    for (size_t k = 0; k < d; k++)
        mean[k] /= weight_sum;

    /* C, the weighted covariance about the weighted mean, plus the ridge. */
    double cov[PRIM__LWLR_MAX_IN * PRIM__LWLR_MAX_IN] = {0}, max_dev2 = 0.0;
    for (size_t i = 0; i < m->n; i++) {
        if (i == skip)
            continue;
        double w = relative_weight(m, i, near, z_near, dz) / weight_sum, dev2 = 0.0;
        for (size_t k = 0; k < d; k++) {
            dz[k] -= mean[k];
            dev2 += dz[k] * dz[k];
        }
        max_dev2 = fmax(max_dev2, dev2);
        for (size_t r = 0; r < d; r++)
            for (size_t c = 0; c <= r; c++)
                cov[r * d + c] += w * dz[r] * dz[c];
    }
    for (size_t k = 0; k < d; k++)
        cov[k * d + k] += m->ridge;

    /* v = (C + ridge I)^-1 z_bar, z_bar = z_near + mean, the weighted mean seen from q. */
    double v[PRIM__LWLR_MAX_IN];
    for (size_t k = 0; k < d; k++)
        v[k] = z_near[k] + mean[k];
    if (!cholesky_solve(cov, d, v))
        return PRIM_ENUMERIC;

    /*
     * e_i = (w_i / W) (1 - v^T (z_i - z_bar)), z_i - z_bar = dz_i - mean: bounded through
     * |v| max |dz_i - mean| before y_out is touched. Only a query some 1e290 spreads from
     * the data gets near an overflow.
     */
    double v2 = 0.0;
    for (size_t k = 0; k < d; k++)
        v2 += v[k] * v[k];
    if (!(sqrt(v2) * sqrt(max_dev2) < 1e290))
        return PRIM_ENUMERIC;

    /* y(q) = sum_i e_i y_i. y_out does not alias the model. */
    double *restrict out = y_out;
    memset(out, 0, m->d_out * sizeof(double));
    for (size_t i = 0; i < m->n; i++) {
        if (i == skip)
            continue;
        double e = equivalent_kernel(m, i, near, z_near, mean, v, weight_sum);
        const double *restrict yi = &m->y[i * m->d_out];
        for (size_t o = 0; o < m->d_out; o++)
            out[o] += e * yi[o];
    }
    return 0;
}

/* y_out must not overlap the model's arrays. */
int
prim__lwlr_eval(const struct prim__lwlr *m, const double *q, double *y_out)
{
    assert(m != NULL && q != NULL && y_out != NULL);
    assert(m->n >= 1 && m->d_in >= 1 && m->d_in <= PRIM__LWLR_MAX_IN && m->d_out >= 1);
    for (size_t k = 0; k < m->d_in; k++) {
        if (!isfinite(q[k]))
            return PRIM_ENUMERIC;
    }
    /*
     * Compute into y_out only once nothing can fail: eval_skipping() checks the distances
     * and the solve before it writes.
     */
    return eval_skipping(m, q, m->n, y_out);
}

/* Checks the shape and copies the samples; the caller fills scale, bandwidth and ridge. */
static int
copy_samples(const double *x, const double *y, size_t n, size_t d_in, size_t d_out,
             struct prim__lwlr *m)
{
    if (x == NULL || y == NULL || n == 0 || d_in == 0 || d_in > PRIM__LWLR_MAX_IN || d_out == 0)
        return PRIM_EINVAL;
    if (n > SIZE_MAX / PRIM__LWLR_MAX_IN || d_out > SIZE_MAX / n)
        return PRIM_EINVAL;
    if (!prim__all_finite(x, n * d_in) || !prim__all_finite(y, n * d_out))
        return PRIM_EINVAL;
    memset(m, 0, sizeof(*m));
    m->x = prim__calloc2(n, d_in, sizeof(double));
    m->y = prim__calloc2(n, d_out, sizeof(double));
    if (m->x == NULL || m->y == NULL) {
        free(m->y);
        free(m->x);
        return PRIM_ENOMEM;
    }
    memcpy(m->x, x, n * d_in * sizeof(double));
    memcpy(m->y, y, n * d_out * sizeof(double));
    m->n = n;
    m->d_in = d_in;
    m->d_out = d_out;
    return 0;
}

/*
 * Sets m->bandwidth to the candidate with the lowest leave-one-out RMSE over all outputs
 * (n >= 2), written to *rmse_out.
 */
static int
choose_bandwidth(struct prim__lwlr *m, const double *bandwidths, size_t n_bandwidths,
                 double *rmse_out)
{
    int status = PRIM_ENOMEM;
    double *y_hat = prim__calloc(m->d_out, sizeof(double));
    double *rmse = prim__calloc(n_bandwidths, sizeof(double));
    if (y_hat == NULL || rmse == NULL)
        goto done;

    for (size_t b = 0; b < n_bandwidths; b++) {
        m->bandwidth = bandwidths[b];
        double se = 0.0;
        for (size_t j = 0; j < m->n; j++) {
            if (eval_skipping(m, &m->x[j * m->d_in], j, y_hat) < 0) {
                se = HUGE_VAL;
                break;
            }
            for (size_t o = 0; o < m->d_out; o++) {
                double e = y_hat[o] - m->y[j * m->d_out + o];
                se += e * e;
            }
        }
        rmse[b] = sqrt(se / ((double)m->n * (double)m->d_out));
    }
    size_t best = n_bandwidths;
    for (size_t b = 0; b < n_bandwidths; b++) {
        if (isfinite(rmse[b]) && (best == n_bandwidths || rmse[b] < rmse[best]))
            best = b;
    }
    /* Only samples so extreme that their scaled distances overflow leave no candidate. */
    if (best == n_bandwidths) {
        status = PRIM_EINVAL;
        goto done;
    }
    double y_max = 0.0;
    for (size_t i = 0; i < m->n * m->d_out; i++)
        y_max = fmax(y_max, fabs(m->y[i]));
    double tie = fmax(LOO_TIE * rmse[best], LOO_FLOOR * y_max);
    size_t pick = best;
    for (size_t b = 0; b < n_bandwidths; b++) {
        if (rmse[b] <= rmse[best] + tie && bandwidths[b] > bandwidths[pick])
            pick = b;
    }
    m->bandwidth = bandwidths[pick];
    *rmse_out = rmse[pick];
    status = 0;

done:
    free(rmse);
    free(y_hat);
    return status;
}

/*
 * Returns 0, PRIM_EINVAL (NULL x, y or out; n, d_in or d_out 0; d_in > PRIM__LWLR_MAX_IN;
 * bandwidths given with n_bandwidths 0 or a value that is not finite and > 0; a sample that
 * is not finite) or PRIM_ENOMEM. With n == 1 there is nothing to leave out: the fit is the
 * sample's value whatever h, the ladder's middle is kept and *loo_rmse is NaN.
 */
int
prim__lwlr_fit(const double *x, const double *y, size_t n, size_t d_in, size_t d_out,
               const double *bandwidths, size_t n_bandwidths, struct prim__lwlr *out,
               double *loo_rmse)
{
    if (out == NULL)
        return PRIM_EINVAL;
    if (bandwidths == NULL) {
        bandwidths = default_bandwidths;
        n_bandwidths = PRIM_ARRAY_SIZE(default_bandwidths);
    }
    if (n_bandwidths == 0)
        return PRIM_EINVAL;
    for (size_t b = 0; b < n_bandwidths; b++) {
        if (!isfinite(bandwidths[b]) || !(bandwidths[b] > 0.0))
            return PRIM_EINVAL;
    }

    struct prim__lwlr m;
    int status = copy_samples(x, y, n, d_in, d_out, &m);
    if (status < 0)
        return status;
    m.ridge = DEFAULT_RIDGE;

    /* D: 1 / standard deviation of each input; 1 where the inputs do not vary. */
    for (size_t k = 0; k < d_in; k++) {
        double mean = 0.0, var = 0.0;
        for (size_t i = 0; i < n; i++)
            mean += x[i * d_in + k];
        mean /= (double)n;
        for (size_t i = 0; i < n; i++)
            var += (x[i * d_in + k] - mean) * (x[i * d_in + k] - mean);
        double sd = sqrt(var / (double)n);
        m.scale[k] = sd > 0.0 && isfinite(1.0 / sd) ? 1.0 / sd : 1.0;
    }

    double rmse = (double)NAN;
    if (n == 1) {
        m.bandwidth = bandwidths[n_bandwidths / 2];
    } else {
        status = choose_bandwidth(&m, bandwidths, n_bandwidths, &rmse);
        if (status < 0) {
            prim__lwlr_fini(&m);
            return status;
        }
    }
    *out = m;
    if (loo_rmse != NULL)
        *loo_rmse = rmse;
    return 0;
}

/*
 * Returns 0, PRIM_EINVAL (the shapes and samples as for prim__lwlr_fit(); a scale,
 * bandwidth or ridge that is not finite and > 0; NULL scale or out) or PRIM_ENOMEM.
 */
int
prim__lwlr_from_parts(const double *x, const double *y, size_t n, size_t d_in, size_t d_out,
                      const double *scale, double bandwidth, double ridge, struct prim__lwlr *out)
{
    if (out == NULL || scale == NULL || d_in == 0 || d_in > PRIM__LWLR_MAX_IN)
        return PRIM_EINVAL;
    for (size_t k = 0; k < d_in; k++) {
        if (!isfinite(scale[k]) || !(scale[k] > 0.0))
            return PRIM_EINVAL;
    }
    if (!isfinite(bandwidth) || !(bandwidth > 0.0) || !isfinite(ridge) || !(ridge > 0.0))
        return PRIM_EINVAL;
    struct prim__lwlr m;
    int status = copy_samples(x, y, n, d_in, d_out, &m);
    if (status < 0)
        return status;
    memcpy(m.scale, scale, d_in * sizeof(double));
    m.bandwidth = bandwidth;
    m.ridge = ridge;
    *out = m;
    return 0;
}

void
prim__lwlr_fini(struct prim__lwlr *m)
{
    if (m == NULL)
        return;
    free(m->y);
    free(m->x);
    memset(m, 0, sizeof(*m));
}
