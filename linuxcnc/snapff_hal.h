/* The snapff HAL component's per-period logic, without HAL (snapff_module.c wraps it for
 * LinuxCNC; core/tests calls it directly): the core's Fig. 8 filter (every term) on the
 * commanded acceleration, and the commanded position delayed to match it.
 *
 * Each period: the gains are taken from the pins (a change goes to the running filter with
 * sf_ff_set_gains: its state kept); the first period fixes the sample time (the thread's
 * period). Refused inputs (gains the core refuses, a period other than the first, a commanded
 * acceleration that is not finite or too large) give a feedforward of 0 (never NaN), the
 * position command passed on undelayed, and the reason as one line of text, once per change
 * of reason; the filter's state is left as it was. */
#ifndef SNAPFF_HAL_H
#define SNAPFF_HAL_H

#include <stddef.h>

#include "snapff/feedforward.h"

typedef struct snapff_hal_in {
    double acc_cmd;     /* commanded acceleration [machine units/s^2] */
    double pos_cmd;     /* commanded position [machine units] */
    double mass, snap_gain, viscous, coulomb, jerk_gain, offset;   /* the terms' gains */
} snapff_hal_in;

typedef struct snapff_hal {
    sf_ff ff;
    sf_ff_config cfg;
    int running;        /* the filter is initialised (the sample time is fixed) */
    long period;        /* [ns], the first period's */
    sf_status status;   /* of the last period: SF_OK, or why it was refused */
    int reason;         /* which input was refused (0: none), for the message */
    double line[SF_FF_DELAY_LINE];   /* the position commands, for the delay */
    unsigned head;
} snapff_hal;

/* Set up: the snap source and the measurement delay [samples] are fixed per instance. */
void snapff_hal_init(snapff_hal *h, sf_ff_snap_source source, unsigned measurement_delay);

/* One period of period_ns: *ff [force units] and *pos_delayed [machine units]. Returns 1 when
 * the refusal's reason changed and msg (of msg_len bytes) holds the message to print
 * (prefixed with name), else 0. */
int snapff_hal_update(snapff_hal *h, const char *name, long period_ns, const snapff_hal_in *in, double *ff,
                      double *pos_delayed, char *msg, size_t msg_len);

#endif
