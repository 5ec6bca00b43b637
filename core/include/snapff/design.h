/**
 * @file design.h
 * @brief The design library: the feedback design, the loop's frequency responses, margins
 *        and closed-loop poles, and the metrics of a run. Shared by the Python package and
 *        the page, so that both compute every number with the same code.
 *
 * Not part of a controller's per-sample set (core/embedded builds without it): these are
 * set-up and analysis computations, in double precision, with no heap and no globals. The
 * caller provides every buffer; the only one of a size that depends on the loop is the
 * eigenvalue workspace (sf_design_work_len).
 *
 * The loop (sf_loop_model) is the one the core's closed loop simulates (loop.h): the modal
 * plant P(z) (plant.h's blocks), the controller C(z) (filter.h's sections) and a measurement
 * delay of d samples, L = C P z^-d, with the error e = r - y_measured into C and C's output
 * into the plant.
 *
 * Frequencies are in Hz, the responses are at z = e^{j 2 pi f ts}.
 */
#ifndef SNAPFF_DESIGN_H
#define SNAPFF_DESIGN_H

#include <stddef.h>
#include <stdint.h>

#include "snapff/filter.h"
#include "snapff/plant.h"
#include "snapff/status.h"

#ifdef SF_SINGLE_PRECISION
#error "the design library is double precision only: build it without SF_SINGLE_PRECISION"
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** A complex number (a frequency response value). */
typedef struct sf_complex {
    double re, im;
} sf_complex;

/** The discrete loop L = C P z^-delay. The arrays are the caller's and are only read. */
typedef struct sf_loop_model {
    const sf_plant_block *blocks;    /**< the plant's blocks (plant.h), force [N] to position [m] */
    size_t n_blocks;                 /**< >= 1 */
    const sf_sos_section *sections;  /**< the controller's sections (filter.h), error [m] to force [N] */
    size_t n_sections;               /**< >= 1 */
    unsigned delay;                  /**< measurement delay [samples], 0 .. SF_MAX_DELAY */
    double ts;                       /**< sample time [s], finite > 0 */
} sf_loop_model;

/* ---- frequency responses ----------------------------------------------------------------- */

/** P(e^{j w ts}) of the blocks at f [Hz], summed block by block: for each block
 *  c (zI - A)^-1 b, with z - 1 formed as expm1(j w ts) (accurate at low frequency, where
 *  z - 1 would cancel). O(n_blocks), no checks. */
sf_complex sf_plant_frf(const sf_plant_block *blocks, size_t n_blocks, double f_hz, double ts);

/** z - 1 at f [Hz], z = e^{j 2 pi f ts}, formed as expm1(j w ts) = (-2 sin^2(w ts / 2), sin(w ts))
 *  without cancellation at low frequency. O(1). */
sf_complex sf_zm1(double f_hz, double ts);

/** sf_plant_frf at a given zm1 = sf_zm1(f, ts): many blocks or block sets at one frequency
 *  without forming it again. O(n_blocks), no checks. */
sf_complex sf_plant_frf_zm1(const sf_plant_block *blocks, size_t n_blocks, sf_complex zm1);

/** C(e^{j w ts}) of the sections at f [Hz], the product of the sections. O(n_sections), no checks. */
sf_complex sf_sos_frf(const sf_sos_section *sections, size_t n_sections, double f_hz, double ts);

/** L = C P z^-delay at f [Hz]. O(n_blocks + n_sections), no checks. */
sf_complex sf_loop_frf(const sf_loop_model *loop, double f_hz);

/* ---- the feedback design ---------------------------------------------------------------- */

/** The PD with lead and a second-order low-pass, and optionally an integrator (PID),
 *  C(s) = K (1 + s/wz) / (1 + s/wp) * [(s + wi) / s] * wl^2 / (s^2 + 2 zl wl s + wl^2),
 *  wz = wc/r, wp = wc r, each factor Tustin-discretised into one section, K set so that the
 *  discrete loop gain |C P z^-delay| is exactly 1 at the crossover. */
typedef struct sf_pd_params {
    double crossover_hz;      /**< wc / 2 pi [Hz], 0 < f < Nyquist */
    double lead_ratio;        /**< r, finite > 1 */
    double lowpass_hz;        /**< wl / 2 pi [Hz], 0 < f < Nyquist */
    double lowpass_damping;   /**< zl, finite > 0 */
    double integrator_hz;     /**< wi / 2 pi [Hz]: 0 for none (the paper's PD), else 0 < f < crossover */
} sf_pd_params;

/** Sections sf_design_pd writes: lead, (integrator,) low-pass. */
#define SF_PD_MAX_SECTIONS 3

/**
 * Design the PD (PID) on a plant: the sections (lead with the gain folded in, the
 * integrator when integrator_hz > 0, then the low-pass) and the gain K [N/m].
 * @param params    the design
 * @param blocks    the plant's blocks, n_blocks >= 1
 * @param delay     measurement delay [samples], 0 .. SF_MAX_DELAY
 * @param ts        sample time [s], finite > 0
 * @param sections  out: the sections, written on success (SF_PD_MAX_SECTIONS room)
 * @param n_sections out: how many: 2, or 3 with the integrator (may be NULL)
 * @param gain      out: K, written on success (may be NULL)
 * @return SF_OK; SF_E_ARG (null pointer, no blocks, delay above SF_MAX_DELAY); SF_E_LIMITS
 *         (a parameter outside its range, a frequency at or above Nyquist); SF_E_NUMERIC
 *         (the plant's response at the crossover is zero or not finite, so no finite K).
 *         Outputs unchanged on error. O(n_blocks).
 */
sf_status sf_design_pd(const sf_pd_params *params, const sf_plant_block *blocks, size_t n_blocks,
                       unsigned delay, double ts, sf_sos_section sections[SF_PD_MAX_SECTIONS],
                       size_t *n_sections, double *gain);

/* ---- margins and poles ------------------------------------------------------------------- */

/** Frequency points of the margins' search grid, log-spaced from 1e-5 Nyquist to just below it. */
#define SF_MARGIN_GRID 40000

/** Robustness of the loop L = C P z^-delay. A margin with no crossing is +infinity and its
 *  frequency NaN; no crossover at all gives crossover_hz NaN. */
typedef struct sf_margins {
    double crossover_hz;          /**< first frequency where |L| = 1 [Hz] */
    double sensitivity_peak_db;   /**< max |S|, S = 1 / (1 + L) [dB] */
    double sensitivity_peak_hz;   /**< where it is [Hz] */
    double modulus_margin;        /**< 1 / max |S| */
    double gain_margin_db;        /**< smallest -20 log10 |L| where L crosses the negative real axis inside the unit circle */
    double gain_margin_hz;
    double phase_margin_deg;      /**< smallest 180 + angle(L) at the |L| = 1 crossings [deg] */
    double phase_margin_hz;
    int stable;                   /**< 1 when every closed-loop pole is strictly inside the unit circle */
    double spectral_radius;       /**< the largest |closed-loop pole| */
} sf_margins;

/** The closed loop's order: 2 n_blocks + 2 n_sections + delay (0 when it overflows size_t). */
size_t sf_design_order(const sf_loop_model *loop);

/** Doubles of workspace sf_design_poles and sf_design_margins need: n (n + 3) for the
 *  loop's order n (0 when it overflows size_t). */
size_t sf_design_work_len(const sf_loop_model *loop);

/**
 * The closed-loop poles: the eigenvalues of the loop's state matrix with r = 0 (plant,
 * controller in transposed direct form II, the delay line), by balancing, Householder
 * reduction to Hessenberg form and the Francis double-shift QR iteration. No polynomial is
 * formed: a cluster of lightly damped modes stays as well conditioned as the state matrix.
 * @param loop      the loop (checked as in sf_design_margins)
 * @param work      workspace of work_len >= sf_design_work_len(loop) doubles
 * @param re, im    out: sf_design_order(loop) values each, the poles (complex pairs adjacent,
 *                  the one with positive imaginary part first), in no particular order
 * @return SF_OK; SF_E_ARG (null pointer, a count of 0, delay above SF_MAX_DELAY, work too
 *         short); SF_E_LIMITS (ts not finite > 0); SF_E_NUMERIC (a coefficient not finite,
 *         or the iteration did not converge within 30 sweeps per pole). Outputs unchanged on
 *         error apart from work. O(n^3).
 */
sf_status sf_design_poles(const sf_loop_model *loop, double *work, size_t work_len, double *re, double *im);

/**
 * The largest |closed-loop pole| (the poles as sf_design_poles): the loop is stable when it is
 * below 1. work as for sf_design_poles.
 * @return as sf_design_poles; *rho unchanged on error. O(n^3).
 */
sf_status sf_design_spectral_radius(const sf_loop_model *loop, double *work, size_t work_len, double *rho);

/**
 * Margins and stability of the loop (see sf_margins). The crossings are found on the grid
 * of SF_MARGIN_GRID points and refined by bisection in log f to the last bit; the
 * sensitivity peak is the grid's largest, refined by golden-section search between its
 * neighbours; the poles as sf_design_poles.
 * @return as sf_design_poles; *out unchanged on error. O(SF_MARGIN_GRID (n_blocks + n_sections) + n^3).
 */
sf_status sf_design_margins(const sf_loop_model *loop, double *work, size_t work_len, sf_margins *out);

/* ---- eq. 10 -------------------------------------------------------------------------------- */

/**
 * The paper's eq. 10 on the modal model (eq. 1): delta = -m sum_i k_i / w_i^2 [kg s^2], the
 * snap feedforward gain that matches P^-1 = m s^2 + delta s^4 + ... at low frequency.
 * @param mass     m [kg], finite > 0
 * @param n_modes  count of modes (0: a rigid body, delta = 0)
 * @param freq_hz  natural frequencies [Hz], finite > 0
 * @param gain     modal gains k, finite
 * @param delta    out [kg s^2]
 * @return SF_OK; SF_E_ARG (null pointer); SF_E_LIMITS (a value outside its range);
 *         SF_E_NUMERIC (delta not finite). O(n_modes).
 */
sf_status sf_design_snap_gain(double mass, size_t n_modes, const double *freq_hz, const double *gain,
                              double *delta);

/* ---- metrics of a run ------------------------------------------------------------------ */

/** max |x[i]| over n samples; NaN when one is NaN; 0 for n = 0. O(n). */
double sf_peak_abs(const double *x, size_t n);

/** sqrt(mean(x^2)) over n >= 1 samples, scaled by the peak where x^2 would overflow (no finite
 *  x gives infinity). O(n). */
double sf_rms(const double *x, size_t n);

/**
 * Settling (the paper's footnote 1): the first sample k in [start, stop) from which every
 * sample up to stop - 1 has |e| <= band.
 * @return k; start when all are within; -1 when the last sample (stop - 1) is outside: it
 *         does not settle in the window. -1 too for start >= stop. O(stop - start).
 */
int64_t sf_settling_index(const double *e, size_t start, size_t stop, double band);

/**
 * The errors against the reference advanced by `advance` samples, in place: e[k] +=
 * r[min(k + advance, n - 1)] - r[k] (with a measurement delay d the loop's reference is
 * delayed by d; advance = d gives the plant's true tracking error). O(n), no checks.
 */
void sf_advance_errors(const double *r, size_t n, size_t advance, double *e);

#ifdef __cplusplus
}
#endif
#endif
