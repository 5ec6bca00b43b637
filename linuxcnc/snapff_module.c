/* snapff as a LinuxCNC HAL realtime component: the paper's Fig. 8 feedforward (the C core's
 * filter, every term) for each of `count` axes.
 *
 *   loadrt snapff count=N [delay=D]
 *   addf snapff.0.update servo-thread
 *
 * Pins of snapff.K: acc-cmd, pos-cmd (in: the commanded acceleration and position, e.g.
 * joint.K.acc-cmd and joint.K.motor-pos-cmd), pos-cmd-delayed (out: the position command
 * delayed as the filter delays its reference, for the PID's command), ff (out: the
 * feedforward force, to add to the PID's output), and the gains (in): mass, snap-gain,
 * viscous, coulomb, jerk-gain, offset; error (out bit) and status (out s32, the core's status)
 * while an input is refused. The thread's period is the sample time (docs/linuxcnc.md).
 *
 * One translation unit with the core's sources it needs (halcompile builds single files). */
#include "rtapi.h"
#include "rtapi_app.h"
#include "hal.h"

#include "../core/src/feedforward.c"
#include "../core/src/status.c"
#include "snapff_hal.c"
#include "hal_common.h"

MODULE_AUTHOR("snapff");
MODULE_DESCRIPTION("snapff: jerk-derivative (snap) feedforward, the paper's Fig. 8");
MODULE_LICENSE("GPL");

static int count = 1;
RTAPI_MP_INT(count, "number of axes");
static int delay = 0;
RTAPI_MP_INT(delay, "measurement delay [periods], 0 .. 62");

typedef struct {
    hal_float_t *acc_cmd, *pos_cmd, *pos_cmd_delayed, *ff;
    hal_float_t *mass, *snap_gain, *viscous, *coulomb, *jerk_gain, *offset;
    hal_bit_t *error;
    hal_s32_t *status;
    snapff_hal h;
    char name[HAL_NAME_LEN + 1];
} axis;

static int comp_id;
static axis *axes;

static void update(void *arg, long period)
{
    axis *a = arg;
    snapff_hal_in in;
    double ff, pos;
    char msg[400];
    in.acc_cmd = *a->acc_cmd;
    in.pos_cmd = *a->pos_cmd;
    in.mass = *a->mass;
    in.snap_gain = *a->snap_gain;
    in.viscous = *a->viscous;
    in.coulomb = *a->coulomb;
    in.jerk_gain = *a->jerk_gain;
    in.offset = *a->offset;
    if (snapff_hal_update(&a->h, a->name, period, &in, &ff, &pos, msg, sizeof msg))
        rtapi_print_msg(a->h.status == SF_OK ? RTAPI_MSG_INFO : RTAPI_MSG_ERR, "%s\n", msg);
    *a->ff = ff;
    *a->pos_cmd_delayed = pos;
    *a->error = a->h.status != SF_OK;
    *a->status = (hal_s32_t)a->h.status;
}

int rtapi_app_main(void)
{
    int i, r;
    /* the snap from the differences of acc-cmd (Fig. 8): the pins carry no planner snap */
    const sf_ff_snap_source src = SF_FF_DIFFERENCE;
    if (delay < 0 || delay > SF_FF_DELAY_LINE - 2) {
        rtapi_print_msg(RTAPI_MSG_ERR, "snapff: delay = %d is out of range: 0 .. %d [periods]\n", delay,
                        SF_FF_DELAY_LINE - 2);
        return -EINVAL;
    }
    comp_id = snapff_hal_start("snapff", count, sizeof *axes, (void **)&axes);
    if (comp_id < 0) return comp_id;
    for (i = 0; i < count; ++i) {
        axis *self = &axes[i];
        rtapi_snprintf(self->name, sizeof self->name, "snapff.%d", i);
        snapff_hal_init(&self->h, src, (unsigned)delay);
        SNAPFF_PIN(float, HAL_IN, self->acc_cmd, "acc-cmd");
        SNAPFF_PIN(float, HAL_IN, self->pos_cmd, "pos-cmd");
        SNAPFF_PIN(float, HAL_OUT, self->pos_cmd_delayed, "pos-cmd-delayed");
        SNAPFF_PIN(float, HAL_OUT, self->ff, "ff");
        SNAPFF_PIN(float, HAL_IN, self->mass, "mass");
        SNAPFF_PIN(float, HAL_IN, self->snap_gain, "snap-gain");
        SNAPFF_PIN(float, HAL_IN, self->viscous, "viscous");
        SNAPFF_PIN(float, HAL_IN, self->coulomb, "coulomb");
        SNAPFF_PIN(float, HAL_IN, self->jerk_gain, "jerk-gain");
        SNAPFF_PIN(float, HAL_IN, self->offset, "offset");
        SNAPFF_PIN(bit, HAL_OUT, self->error, "error");
        SNAPFF_PIN(s32, HAL_OUT, self->status, "status");
        if ((r = snapff_hal_export(self->name, update, self, comp_id)) != 0) goto fail;
    }
    r = 0;
fail:
    return snapff_hal_finish(comp_id, r);
}

void rtapi_app_exit(void) { hal_exit(comp_id); }
