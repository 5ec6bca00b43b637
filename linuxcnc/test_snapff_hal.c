/* The HAL component's per-period function called directly (snapff_hal.c, what snapff.so runs
 * each servo period): on the paper's move its feedforward is the core's Fig. 8 filter's, bit for
 * bit, and its delayed position command the command delayed by the filter's lag; refused
 * inputs (gains the core refuses, a period that changes, an acceleration that is not finite)
 * give 0 and a message, never NaN, and leave the filter's state as it was. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"
#include "snapff_hal.h"

#define PERIOD 250000L

int main(void)
{
    const sf_plan_limits lim = {0.08, 0.5, 10.0, 2000.0, 1e6, 0.25e-3};
    sf_plan plan;
    sf_sampler smp;
    sf_ff ref;
    sf_ff_config c = {0};
    snapff_hal h;
    snapff_hal_in in = {0, 0, 10.0, -5.348065e-7, 0, 0, 0, 0};
    char msg[400];
    double prev_pos = 0, ff, pos;
    long k, n;
    c.mass = 10.0;
    c.snap_gain = -5.348065e-7;
    c.ts = (double)PERIOD * 1e-9;
    c.snap_source = SF_FF_DIFFERENCE;
    CHECK(sf_plan_compute(&plan, &lim) == SF_OK && sf_ff_init(&ref, &c) == SF_OK, "setup");
    sf_sampler_init(&smp, &plan, -20);
    snapff_hal_init(&h, SF_FF_DIFFERENCE, 0);
    n = (long)plan.total_samples + 220;
    for (k = 0; k < n; ++k) {
        sf_plan_state s;
        sf_ff_out o;
        sf_sampler_step(&smp, &s);
        in.acc_cmd = s.acceleration;
        in.pos_cmd = s.position;
        CHECK(snapff_hal_update(&h, "snapff.0", PERIOD, &in, &ff, &pos, msg, sizeof msg) == 0, "k=%ld: %s", k, msg);
        sf_ff_step(&ref, s.acceleration, 0, &o);
        CHECK(memcmp(&ff, &o.force, sizeof ff) == 0, "k=%ld: ff %.17g, the filter's %.17g", k, ff, o.force);
        CHECK(pos == prev_pos, "k=%ld: pos-cmd-delayed %.17g, the command a period before %.17g", k, pos, prev_pos);
        prev_pos = s.position;
    }
    /* refusals: 0 out, a message once, the state kept (the next good period equals the filter's) */
    in.acc_cmd = 1.0;
    in.mass = -1;
    CHECK(snapff_hal_update(&h, "snapff.0", PERIOD, &in, &ff, &pos, msg, sizeof msg) == 1 && ff == 0 &&
          h.status == SF_E_LIMITS && strstr(msg, "gains refused") != NULL, "mass -1: %s", msg);
    CHECK(snapff_hal_update(&h, "snapff.0", PERIOD, &in, &ff, &pos, msg, sizeof msg) == 0 && ff == 0, "once");
    in.mass = 10.0;
    in.snap_gain = (double)NAN;
    CHECK(snapff_hal_update(&h, "snapff.0", PERIOD, &in, &ff, &pos, msg, sizeof msg) == 0 && ff == 0 &&
          h.status == SF_E_NUMERIC, "delta NaN: still refused (%d)", (int)h.status);
    in.snap_gain = -5.348065e-7;
    CHECK(snapff_hal_update(&h, "snapff.0", PERIOD + 1, &in, &ff, &pos, msg, sizeof msg) == 1 && ff == 0 &&
          strstr(msg, "period changed") != NULL, "period: %s", msg);
    in.acc_cmd = (double)NAN;
    CHECK(snapff_hal_update(&h, "snapff.0", PERIOD, &in, &ff, &pos, msg, sizeof msg) == 1 && ff == 0 &&
          strstr(msg, "not finite") != NULL, "NaN acc: %s", msg);
    in.acc_cmd = 1.0;
    CHECK(snapff_hal_update(&h, "snapff.0", PERIOD, &in, &ff, &pos, msg, sizeof msg) == 1 &&
          strstr(msg, "running again") != NULL, "recovers: %s", msg);
    {
        sf_ff_out o;
        sf_ff_step(&ref, 1.0, 0, &o);
        CHECK(memcmp(&ff, &o.force, sizeof ff) == 0 && isfinite(ff), "state kept: %.17g vs %.17g", ff, o.force);
    }
    return check_summary();
}
