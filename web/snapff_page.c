/*
 * The WebAssembly side of `snapff page`: one call computes what the page shows, from the
 * inputs the page wrote into page_in[], with the C core doing every per-sample loop (planner,
 * sampler, Fig. 8, closed loop) exactly as under Python.
 *
 * THIS FILE IS THE PAGE'S, NOT THE CORE'S. The core (core/) has no heap and no globals; this
 * shim holds the page's state in static buffers (inputs, outputs, signals of at most
 * PAGE_MAX_SAMPLES samples), because a WebAssembly module without a libc heap is the simplest
 * thing a page can load from file:. It is compiled only for the page (web/build.sh).
 *
 * Every computation is the core's: the planner, sampler, Fig. 8 filter and closed loop
 * (as under Python), and the design library (snapff/design.h: the PD design, the margins,
 * the closed-loop poles, eq. 10, the peaks, RMS and settling time), the functions
 * src/snapff/feedback.py, analysis.py and simulate.py call. The sensor noise is the core's
 * generator (snapff/noise.h), the one snapff simulate draws. What is left here is the page's:
 * its buffers, the machine's scaling of the model (ModalPlant.scaled), the three
 * feedforwards run one after the other, and the cache of the design while its inputs stay.
 * A stop or a retarget at a chosen sample of the move (issue 21's "stop at" / "retarget at")
 * is the core's too: sf_sampler_state at that sample, sf_plan_stop or sf_plan_from with the
 * move's limits, sf_sampler_retarget, and one record through which the Fig. 8 filter and the
 * loop run on without a restart.
 * tests/test_page.py holds the page to snapff simulate's numbers, noise included.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "snapff/design.h"
#include "snapff/feedforward.h"
#include "snapff/loop.h"
#include "snapff/noise.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"
#include "snapff/status.h"
#include "page_limits.h"

#define EXPORT(name) __attribute__((export_name(#name)))

/* Longest record the page simulates (rest + move + rest) [samples]. */
#define PAGE_MAX_SAMPLES 262144
#define PAGE_KINDS 3             /* none, acceleration, snap */

/* The inputs, one double each, in this order (page.js writes them by these indices). */
enum {
    IN_TS, IN_MASS, IN_N_MODES,
    IN_MODE_FREQ, IN_MODE_DAMP = IN_MODE_FREQ + PAGE_MAX_MODES, IN_MODE_GAIN = IN_MODE_DAMP + PAGE_MAX_MODES,
    IN_DISTANCE = IN_MODE_GAIN + PAGE_MAX_MODES, IN_V_MAX, IN_A_MAX, IN_J_MAX, IN_D_MAX,
    IN_PRE, IN_POST,
    IN_CROSSOVER, IN_LEAD_RATIO, IN_LOWPASS_HZ, IN_LOWPASS_DAMPING, IN_MAX_SENS_DB,
    IN_KIND, IN_SNAP_SOURCE, IN_FF_MASS, IN_FF_SNAP_GAIN,
    IN_MASS_SCALE, IN_FREQ_SCALE, IN_DAMPING_SCALE,
    IN_NOISE_STD, IN_SEED, IN_DELAY, IN_QUANTUM, IN_FORCE_LIMIT,
    /* the machine's friction (sf_friction) and the feedforward's other terms (sf_ff_config) */
    IN_FR_COULOMB, IN_FR_VISCOUS, IN_FR_STRIBECK, IN_FR_STRIBECK_VELOCITY,
    IN_FF_VISCOUS, IN_FF_COULOMB, IN_FF_JERK_GAIN, IN_FF_OFFSET, IN_FF_COULOMB_VELOCITY,
    /* the switch (SWITCH_*): at sample IN_SWITCH_AT of the move, one inside it (1 .. its samples
     * - 1, as Profile.retarget and snapff simulate --retarget take it), a stop, or a retarget to
     * rest at IN_SWITCH_TARGET [m] (absolute: the move starts at 0) */
    IN_SWITCH, IN_SWITCH_AT, IN_SWITCH_TARGET,
    IN_COUNT
};

/* The outputs. Per kind k (0 none, 1 acceleration, 2 snap) at OUT_KIND + k * KIND_STRIDE. */
enum {
    OUT_STAGE, OUT_CORE_STATUS, OUT_SAMPLES, OUT_MOVE_SAMPLES, OUT_ORDER, OUT_PRE,
    OUT_GAIN, OUT_SENS_DB, OUT_SENS_HZ, OUT_MODEL_STABLE, OUT_MACHINE_STABLE,
    OUT_DELTA_MODEL, OUT_DELTA_MACHINE, OUT_MACHINE_MASS, OUT_DESIGN_MS,
    OUT_SOS,                                     /* 2 sections x (b0 b1 b2 a1 a2) */
    OUT_KIND = OUT_SOS + 10,
    K_PEAK_MOTION = 0, K_PEAK_OPEN_LOOP, K_PEAK_FORCE, K_SETTLING, K_RMS, K_LAG, K_MOVE_START,
    KIND_STRIDE,
    /* loop_margins of the model's loop, and the largest closed-loop pole |z| of model and machine */
    OUT_CROSSOVER_HZ = OUT_KIND + PAGE_KINDS * KIND_STRIDE, OUT_PM_DEG, OUT_PM_HZ, OUT_GM_DB, OUT_GM_HZ,
    OUT_MODEL_RHO, OUT_MACHINE_RHO,
    /* the motion simulated: the move's samples, or with a switch the move's up to it and the
     * new plan's; and the switch: the record's sample of the new plan's first, its samples, where
     * it comes to rest, its sf_plan.outside, and the state it starts from (p, v, a, j) */
    OUT_MOTION_SAMPLES, OUT_SWITCH_INDEX, OUT_SWITCH_SAMPLES, OUT_SWITCH_TARGET, OUT_SWITCH_OUTSIDE,
    OUT_SWITCH_START,
    OUT_COUNT = OUT_SWITCH_START + 4
};

/* Where a run stopped (OUT_STAGE); page.js names the field for each. */
enum {
    STAGE_OK = 0, STAGE_INPUT, STAGE_PLAN, STAGE_TOO_LONG, STAGE_MODEL, STAGE_MACHINE,
    STAGE_DESIGN_NYQUIST, STAGE_UNSTABLE, STAGE_SENSITIVITY, STAGE_FEEDFORWARD, STAGE_LOOP,
    STAGE_SWITCH,     /* the planner refused the stop or the retarget (or the sampler the switch) */
    STAGE_SWITCH_AT   /* the switch's sample is not one inside the move (1 .. its samples - 1) */
};

/* What happens to the move at IN_SWITCH_AT (IN_SWITCH). */
enum { SWITCH_NONE = 0, SWITCH_STOP, SWITCH_RETARGET };

static double page_in[IN_COUNT];
static double page_out[OUT_COUNT];
static double sig_acc[PAGE_MAX_SAMPLES], sig_jerk[PAGE_MAX_SAMPLES], sig_snap[PAGE_MAX_SAMPLES];
static double sig_noise[PAGE_MAX_SAMPLES];
static double sig_ref[PAGE_MAX_SAMPLES], sig_ref_shown[PAGE_MAX_SAMPLES], sig_open_loop[PAGE_MAX_SAMPLES];
static double sig_setpoint[PAGE_MAX_SAMPLES];    /* the planned position [m], switch included */
static double sig_original[PAGE_MAX_SAMPLES];    /* with a switch: the move's planned position without it [m] */
static double sig_force[PAGE_KINDS][PAGE_MAX_SAMPLES];     /* feedforward force [N] */
static double sig_error[PAGE_KINDS][PAGE_MAX_SAMPLES];     /* servo error [m] */
static double sig_control[PAGE_KINDS][PAGE_MAX_SAMPLES];   /* force u [N] */
static sf_plan page_plan;
static sf_plan page_switch_plan;   /* the stop or retarget, from the move's state at the switch */
static sf_loop page_loop;
/* The design library's workspace for the largest loop the page holds: the rigid body and
 * PAGE_MAX_MODES modes, the PD's two sections, the longest delay. */
#define PAGE_ORDER (2 * (PAGE_MAX_MODES + 1) + 2 * 2 + SF_MAX_DELAY)
static double design_work[PAGE_ORDER * (PAGE_ORDER + 3)];

EXPORT(page_input) double *page_input(void) { return page_in; }
EXPORT(page_output) double *page_output(void) { return page_out; }
EXPORT(page_input_count) int page_input_count(void) { return IN_COUNT; }
EXPORT(page_output_count) int page_output_count(void) { return OUT_COUNT; }
EXPORT(page_max_samples) int page_max_samples(void) { return PAGE_MAX_SAMPLES; }
EXPORT(page_max_modes) int page_max_modes(void) { return PAGE_MAX_MODES; }
EXPORT(page_acceleration) double *page_acceleration(void) { return sig_acc; }
EXPORT(page_reference) double *page_reference(void) { return sig_ref_shown; }
EXPORT(page_setpoint) double *page_setpoint(void) { return sig_setpoint; }
EXPORT(page_original) double *page_original(void) { return sig_original; }
EXPORT(page_force) double *page_force(int kind) { return sig_force[kind]; }
EXPORT(page_error) double *page_error(int kind) { return sig_error[kind]; }
EXPORT(page_control) double *page_control(int kind) { return sig_control[kind]; }

/* The core's own text for a status (status.c), for the page's messages. */
EXPORT(page_status_name) const char *page_status_name(int status) { return sf_status_name((sf_status)status); }
EXPORT(page_status_text) const char *page_status_text(int status)
{
    return sf_status_str((sf_status)status);
}

/* ---- the plant ------------------------------------------------------------------------ */

/* The discrete plant of a modal model, as ModalPlant.discretize: rigid body, then each mode
 * with gain k / m. */
static sf_status plant_blocks(sf_plant_config *cfg, double mass, int n_modes, const double *freq,
                              const double *damping, const double *gain, double ts)
{
    const double two_pi = 2 * 3.141592653589793;
    sf_status st = sf_plant_rigid_block(&cfg->block[0], mass, ts);
    int i;
    for (i = 0; i < n_modes && st == SF_OK; ++i)
        st = sf_plant_mode_block(&cfg->block[i + 1], two_pi * freq[i], damping[i], gain[i] / mass, ts);
    cfg->n_blocks = (size_t)n_modes + 1;
    return st;
}

/* The loop the design library analyses: the plant's blocks with the page's sections. */
static sf_loop_model loop_model(const sf_plant_config *p, const sf_sos_config *c, unsigned delay, double ts)
{
    sf_loop_model m;
    m.blocks = p->block;
    m.n_blocks = p->n_blocks;
    m.sections = c->section;
    m.n_sections = c->n_sections;
    m.delay = delay;
    m.ts = ts;
    return m;
}

/* SimulationResult.summary's settling time after the move [s]; -1 when it does not settle
 * (Python's None). */
static double settling(const double *e, size_t start, size_t n, double ts, double band)
{
    const int64_t k = sf_settling_index(e, start, n, band);
    return k < 0 ? -1 : (double)(k - (int64_t)start) * ts;
}

/* ---- the design, kept while its inputs do not change -------------------------------------- */

static double design_key[IN_COUNT];
static int design_valid;
static sf_sos_config design_sos;
static double design_gain, design_sens_db, design_sens_hz;
static double design_crossover_hz, design_pm_deg, design_pm_hz, design_gm_db, design_gm_hz, design_rho;
static int design_stable, design_stage;

static int same_design_inputs(void)
{
    static const int keys[] = {IN_TS, IN_MASS, IN_N_MODES, IN_CROSSOVER, IN_LEAD_RATIO, IN_LOWPASS_HZ,
                               IN_LOWPASS_DAMPING, IN_DELAY};
    size_t i;
    int j;
    if (!design_valid) return 0;
    for (i = 0; i < sizeof keys / sizeof keys[0]; ++i)
        if (memcmp(&design_key[keys[i]], &page_in[keys[i]], sizeof(double)) != 0) return 0;
    for (j = 0; j < 3 * PAGE_MAX_MODES; ++j)
        if (memcmp(&design_key[IN_MODE_FREQ + j], &page_in[IN_MODE_FREQ + j], sizeof(double)) != 0) return 0;
    return 1;
}

/* pd_lowpass on the model: sections, gain, margins and stability (design.h). */
static int design(const sf_plant_config *model, double ts, unsigned delay)
{
    sf_pd_params p;
    sf_sos_config c;
    sf_loop_model lm;
    sf_margins m;
    p.crossover_hz = page_in[IN_CROSSOVER];
    p.lead_ratio = page_in[IN_LEAD_RATIO];
    p.lowpass_hz = page_in[IN_LOWPASS_HZ];
    p.lowpass_damping = page_in[IN_LOWPASS_DAMPING];
    p.integrator_hz = 0;   /* the page designs the paper's PD */
    if (!(p.crossover_hz < 0.5 / ts) || !(p.lowpass_hz < 0.5 / ts)) return STAGE_DESIGN_NYQUIST;
    if (sf_design_pd(&p, model->block, model->n_blocks, delay, ts, c.section, &c.n_sections, &design_gain) != SF_OK)
        return STAGE_INPUT;
    lm = loop_model(model, &c, delay, ts);
    if (sf_design_margins(&lm, design_work, sizeof design_work / sizeof design_work[0], &m) != SF_OK)
        return STAGE_INPUT;
    design_sos = c;
    design_sens_db = m.sensitivity_peak_db;
    design_sens_hz = m.sensitivity_peak_hz;
    design_crossover_hz = m.crossover_hz;
    design_pm_deg = m.phase_margin_deg;
    design_pm_hz = m.phase_margin_hz;
    design_gm_db = m.gain_margin_db;
    design_gm_hz = m.gain_margin_hz;
    design_rho = m.spectral_radius;
    design_stable = m.stable;
    return design_stable ? STAGE_OK : STAGE_UNSTABLE;
}

/* ---- the run -------------------------------------------------------------------------- */

static int fail(int stage, int status)
{
    page_out[OUT_STAGE] = stage;
    page_out[OUT_CORE_STATUS] = status;
    return stage;
}

/* Everything the page shows, from page_in[]. Returns the stage that failed (0: all done);
 * on failure the signals of the last good run are kept only in part, so the page keeps its
 * own copy of what it drew. */
EXPORT(page_run) int page_run(void)
{
    const double ts = page_in[IN_TS], model_mass = page_in[IN_MASS];
    const int n_modes = (int)page_in[IN_N_MODES];
    const double *freq = &page_in[IN_MODE_FREQ], *damp = &page_in[IN_MODE_DAMP], *gain = &page_in[IN_MODE_GAIN];
    double mfreq[PAGE_MAX_MODES], mdamp[PAGE_MAX_MODES];
    sf_plant_config model, machine;
    sf_loop_config lc;
    sf_plan_limits lim;
    sf_sampler smp;
    sf_status st;
    const unsigned delay = (unsigned)page_in[IN_DELAY];
    const int64_t pre = (int64_t)page_in[IN_PRE], post = (int64_t)page_in[IN_POST];
    const int kind_sel = (int)page_in[IN_KIND];
    const int sw = (int)page_in[IN_SWITCH];
    const double switch_at = page_in[IN_SWITCH_AT];
    int64_t at = 0, motion, record;
    size_t n;
    int i;

    memset(page_out, 0, sizeof page_out);
    if (n_modes < 0 || n_modes > PAGE_MAX_MODES || kind_sel < 0 || kind_sel >= PAGE_KINDS ||
        delay > SF_MAX_DELAY || pre < 1 || post < 0 || sw < SWITCH_NONE || sw > SWITCH_RETARGET)
        return fail(STAGE_INPUT, SF_E_ARG);
    /* the move */
    lim.distance = page_in[IN_DISTANCE]; lim.v_max = page_in[IN_V_MAX]; lim.a_max = page_in[IN_A_MAX];
    lim.j_max = page_in[IN_J_MAX]; lim.d_max = page_in[IN_D_MAX]; lim.ts = ts;
    st = sf_plan_compute(&page_plan, &lim);
    if (st != SF_OK) return fail(STAGE_PLAN, st);
    page_out[OUT_MOVE_SAMPLES] = (double)page_plan.total_samples;
    page_out[OUT_ORDER] = page_plan.order;
    motion = page_plan.total_samples;
    if (sw != SWITCH_NONE) {
        /* the stop or retarget from the move's state at sample `at`, with the move's own limits:
         * the state the running sampler will hand over there (sf_sampler_state) */
        sf_sampler at_switch;
        sf_plan_start from;
        if (!(switch_at >= 1 && switch_at <= (double)page_plan.total_samples - 1 && switch_at == floor(switch_at)))
            return fail(STAGE_SWITCH_AT, SF_E_ARG);
        at = (int64_t)switch_at;
        sf_sampler_init(&at_switch, &page_plan, at);
        sf_sampler_state(&at_switch, &from);
        st = sw == SWITCH_STOP ? sf_plan_stop(&page_switch_plan, &from, &lim)
                               : sf_plan_from(&page_switch_plan, &from, page_in[IN_SWITCH_TARGET], &lim);
        if (st != SF_OK) return fail(STAGE_SWITCH, st);
        page_out[OUT_SWITCH_SAMPLES] = (double)page_switch_plan.total_samples;
        page_out[OUT_SWITCH_TARGET] = page_switch_plan.target;
        page_out[OUT_SWITCH_OUTSIDE] = page_switch_plan.outside;
        page_out[OUT_SWITCH_START + 0] = from.position;
        page_out[OUT_SWITCH_START + 1] = from.velocity;
        page_out[OUT_SWITCH_START + 2] = from.acceleration;
        page_out[OUT_SWITCH_START + 3] = from.jerk;
        motion = at + page_switch_plan.total_samples;
    }
    page_out[OUT_MOTION_SAMPLES] = (double)motion;
    /* the record: rest, the motion (or the move, if the switch ends it sooner: the move without
     * the switch is drawn beside it), then rest */
    record = motion > page_plan.total_samples ? motion : page_plan.total_samples;
    if ((double)pre + (double)record + 1 + (double)post > PAGE_MAX_SAMPLES)
        return fail(STAGE_TOO_LONG, SF_E_ARG);
    n = (size_t)(pre + record + 1 + post);
    page_out[OUT_SAMPLES] = (double)n;
    page_out[OUT_PRE] = (double)pre;
    page_out[OUT_SWITCH_INDEX] = sw == SWITCH_NONE ? -1 : (double)(pre + at);
    /* the model, and eq. 10 on it */
    st = plant_blocks(&model, model_mass, n_modes, freq, damp, gain, ts);
    if (st == SF_OK) st = sf_design_snap_gain(model_mass, (size_t)n_modes, freq, gain, &page_out[OUT_DELTA_MODEL]);
    if (st != SF_OK) return fail(STAGE_MODEL, st);
    /* the machine: ModalPlant.scaled */
    {
        const double mm = model_mass * page_in[IN_MASS_SCALE];
        for (i = 0; i < n_modes; ++i) {
            mfreq[i] = freq[i] * page_in[IN_FREQ_SCALE];
            mdamp[i] = damp[i] * page_in[IN_DAMPING_SCALE];
        }
        st = plant_blocks(&machine, mm, n_modes, mfreq, mdamp, gain, ts);
        if (st == SF_OK) st = sf_design_snap_gain(mm, (size_t)n_modes, mfreq, gain, &page_out[OUT_DELTA_MACHINE]);
        if (st != SF_OK) return fail(STAGE_MACHINE, st);
        page_out[OUT_MACHINE_MASS] = mm;
    }
    /* the feedback, designed on the model (kept while its inputs are the same) */
    if (!same_design_inputs()) {
        design_stage = design(&model, ts, delay);
        memcpy(design_key, page_in, sizeof page_in);
        design_valid = 1;
    }
    page_out[OUT_GAIN] = design_gain;
    page_out[OUT_SENS_DB] = design_sens_db;
    page_out[OUT_SENS_HZ] = design_sens_hz;
    page_out[OUT_MODEL_STABLE] = design_stable;
    page_out[OUT_CROSSOVER_HZ] = design_crossover_hz;
    page_out[OUT_PM_DEG] = design_pm_deg;
    page_out[OUT_PM_HZ] = design_pm_hz;
    page_out[OUT_GM_DB] = design_gm_db;
    page_out[OUT_GM_HZ] = design_gm_hz;
    page_out[OUT_MODEL_RHO] = design_rho;
    for (i = 0; i < 2; ++i) {
        page_out[OUT_SOS + 5 * i + 0] = design_sos.section[i].b0;
        page_out[OUT_SOS + 5 * i + 1] = design_sos.section[i].b1;
        page_out[OUT_SOS + 5 * i + 2] = design_sos.section[i].b2;
        page_out[OUT_SOS + 5 * i + 3] = design_sos.section[i].a1;
        page_out[OUT_SOS + 5 * i + 4] = design_sos.section[i].a2;
    }
    if (design_stage != STAGE_OK) return fail(design_stage, SF_OK);
    if (page_in[IN_MAX_SENS_DB] == page_in[IN_MAX_SENS_DB] && design_sens_db > page_in[IN_MAX_SENS_DB])
        return fail(STAGE_SENSITIVITY, SF_OK);
    {
        const sf_loop_model lm = loop_model(&machine, &design_sos, delay, ts);
        st = sf_design_spectral_radius(&lm, design_work, sizeof design_work / sizeof design_work[0],
                                       &page_out[OUT_MACHINE_RHO]);
        if (st != SF_OK) return fail(STAGE_MACHINE, st);
        page_out[OUT_MACHINE_STABLE] = page_out[OUT_MACHINE_RHO] < 1.0;
    }
    /* the setpoint, from rest pre samples before the move; with a switch, the move up to it and
     * the same sampler switched to the stop or retarget there (sf_sampler_retarget checks that
     * the new plan starts at the sampler's state) */
    sf_sampler_init(&smp, &page_plan, -pre);
    if (sw == SWITCH_NONE) {
        sf_sampler_process(&smp, sig_setpoint, NULL, sig_acc, sig_jerk, sig_snap, n);
    } else {
        const size_t before = (size_t)(pre + at);
        sf_sampler_process(&smp, sig_setpoint, NULL, sig_acc, sig_jerk, sig_snap, before);
        st = sf_sampler_retarget(&smp, &page_switch_plan);
        if (st != SF_OK) return fail(STAGE_SWITCH, st);
        sf_sampler_process(&smp, sig_setpoint + before, NULL, sig_acc + before, sig_jerk + before,
                           sig_snap + before, n - before);
        sf_sampler_init(&smp, &page_plan, -pre);
        sf_sampler_process(&smp, sig_original, NULL, NULL, NULL, NULL, n);
    }
    if (page_in[IN_NOISE_STD] > 0) {   /* the core's generator, as snapff simulate draws it */
        sf_noise g;
        sf_noise_seed(&g, (uint64_t)page_in[IN_SEED]);
        sf_noise_fill(&g, page_in[IN_NOISE_STD], sig_noise, n);
    }
    /* the loop on the machine */
    lc.plant = machine;
    lc.controller = design_sos;
    lc.delay = delay;
    lc.quantization = page_in[IN_QUANTUM];
    lc.force_limit = page_in[IN_FORCE_LIMIT];
    lc.friction.coulomb = page_in[IN_FR_COULOMB];
    lc.friction.viscous = page_in[IN_FR_VISCOUS];
    lc.friction.stribeck = page_in[IN_FR_STRIBECK];
    lc.friction.stribeck_velocity = page_in[IN_FR_STRIBECK_VELOCITY];
    st = sf_loop_init(&page_loop, &lc);
    if (st != SF_OK) return fail(STAGE_LOOP, st);
    for (i = 0; i < PAGE_KINDS; ++i) {
        /* feedforward_signals for none (f = 0), acceleration (m a) and snap (m a + delta s), the
         * latter two with the other terms (FeedforwardSpec.gains) */
        sf_ff ff;
        sf_ff_config fc;
        sf_loop_signals out;
        double *k_out = &page_out[OUT_KIND + i * KIND_STRIDE];
        size_t start, stop;
        const int src = i == 2 ? (int)page_in[IN_SNAP_SOURCE] : SF_FF_EXACT;
        fc.mass = i == 0 ? 0.0 : page_in[IN_FF_MASS];
        fc.snap_gain = i == 2 ? page_in[IN_FF_SNAP_GAIN] : 0.0;
        fc.ts = ts;
        fc.snap_source = (sf_ff_snap_source)src;
        fc.measurement_delay = delay;
        fc.viscous = i == 0 ? 0.0 : page_in[IN_FF_VISCOUS];
        fc.coulomb = i == 0 ? 0.0 : page_in[IN_FF_COULOMB];
        fc.jerk_gain = i == 0 ? 0.0 : page_in[IN_FF_JERK_GAIN];
        fc.offset = i == 0 ? 0.0 : page_in[IN_FF_OFFSET];
        fc.coulomb_velocity = page_in[IN_FF_COULOMB_VELOCITY];
        st = sf_ff_init(&ff, &fc);
        if (st != SF_OK) return fail(STAGE_FEEDFORWARD, st);
        sf_ff_process_jerk(&ff, sig_acc, src == SF_FF_EXACT ? sig_jerk : NULL, src == SF_FF_EXACT ? sig_snap : NULL,
                           sig_force[i], sig_ref, NULL, n);
        if (i == kind_sel) memcpy(sig_ref_shown, sig_ref, n * sizeof(double));
        out.error = sig_error[i];
        out.measured_error = NULL;
        out.control = sig_control[i];
        out.output = NULL;
        out.open_loop_error = sig_open_loop;
        sf_loop_reset(&page_loop);
        sf_loop_process(&page_loop, sig_ref, sig_force[i], page_in[IN_NOISE_STD] > 0 ? sig_noise : NULL, &out, n);
        if (delay > 0) {
            /* the loop's reference is delayed by the measurement delay to match the measurement;
             * the plant's tracking error is r[k + delay] - y[k] (SimulationResult.aligned_errors) */
            sf_advance_errors(sig_ref, n, delay, sig_error[i]);
            sf_advance_errors(sig_ref, n, delay, sig_open_loop);
        }
        start = (size_t)pre + ff.lag;
        stop = start + (size_t)motion;
        k_out[K_PEAK_OPEN_LOOP] = sf_peak_abs(sig_open_loop + start, stop - start);
        k_out[K_PEAK_MOTION] = sf_peak_abs(sig_error[i] + start, stop - start);
        k_out[K_PEAK_FORCE] = sf_peak_abs(sig_control[i], n);
        k_out[K_SETTLING] = settling(sig_error[i], stop, n, ts, 10e-9);
        k_out[K_RMS] = sf_rms(sig_error[i], n);
        k_out[K_LAG] = ff.lag;
        k_out[K_MOVE_START] = (double)start;
    }
    return fail(STAGE_OK, SF_OK);
}
