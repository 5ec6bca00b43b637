/* The snapff HAL component's per-period logic (snapff_hal.h). */
#include "snapff_hal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

enum { OK = 0, BAD_GAINS, BAD_PERIOD, BAD_ACC };

void snapff_hal_init(snapff_hal *h, sf_ff_snap_source source, unsigned measurement_delay)
{
    memset(h, 0, sizeof *h);
    h->cfg.snap_source = source;
    h->cfg.measurement_delay = measurement_delay;
}

int snapff_hal_update(snapff_hal *h, const char *name, long period_ns, const snapff_hal_in *in, double *ff,
                      double *pos_delayed, char *msg, size_t msg_len)
{
    sf_ff_config c = h->cfg;
    sf_status st = SF_OK;
    int reason = OK, changed;
    sf_ff_out o;
    c.mass = in->mass;
    c.snap_gain = in->snap_gain;
    c.viscous = in->viscous;
    c.coulomb = in->coulomb;
    c.jerk_gain = in->jerk_gain;
    c.offset = in->offset;
    if (!h->running) {
        c.ts = (double)period_ns * 1e-9;
        st = sf_ff_init(&h->ff, &c);
        if (st == SF_OK) {
            h->running = 1;
            h->period = period_ns;
            h->cfg = c;
        } else {
            reason = BAD_GAINS;
        }
    } else if (period_ns != h->period) {
        st = SF_E_ARG;
        reason = BAD_PERIOD;
    } else if (memcmp(&c, &h->cfg, sizeof c) != 0) {
        st = sf_ff_set_gains(&h->ff, &c);
        if (st == SF_OK) h->cfg = c;
        else reason = BAD_GAINS;
    }
    if (reason == OK && !(fabs(in->acc_cmd) < SF_FF_ACC_MAX)) {   /* also NaN */
        st = SF_E_NUMERIC;
        reason = BAD_ACC;
    }
    /* the position commands, delayed as the filter delays its reference */
    h->line[h->head] = in->pos_cmd;
    if (reason == OK) {
        sf_ff_step(&h->ff, in->acc_cmd, 0, &o);
        *ff = o.force;
        *pos_delayed = h->line[(h->head - h->ff.lag - h->cfg.measurement_delay) & (SF_FF_DELAY_LINE - 1u)];
    } else {
        *ff = 0;
        *pos_delayed = in->pos_cmd;
    }
    h->head = (h->head + 1u) & (SF_FF_DELAY_LINE - 1u);
    changed = reason != h->reason;
    h->reason = reason;
    h->status = st;
    if (!changed) return 0;
    if (reason == OK)
        snprintf(msg, msg_len, "%s: running again (ts %.9g s)", name, h->cfg.ts);
    else if (reason == BAD_PERIOD)
        snprintf(msg, msg_len, "%s: the thread's period changed from %ld to %ld ns: refused (the filter's sample "
                 "time is fixed); feedforward 0 until it is back", name, h->period, period_ns);
    else if (reason == BAD_ACC)
        snprintf(msg, msg_len, "%s: acc-cmd = %g is not finite or too large (|a| < %g): refused, feedforward 0",
                 name, in->acc_cmd, SF_FF_ACC_MAX);
    else
        snprintf(msg, msg_len, "%s: gains refused by the core (%s: mass %g >= 0, snap-gain %g, viscous %g, "
                 "coulomb %g, jerk-gain %g, offset %g must be finite; period %ld ns): feedforward 0",
                 name, sf_status_str(st), in->mass, in->snap_gain, in->viscous, in->coulomb, in->jerk_gain,
                 in->offset, period_ns);
    return 1;
}
