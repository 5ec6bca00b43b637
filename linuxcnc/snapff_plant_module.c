/* snapff_plant: the modal plant of snapff (a rigid body and up to 3 flexible modes, the exact
 * zero-order hold of each, the C core's sf_plant) as a HAL realtime component, so that the
 * paper's loop can be closed inside HAL: LinuxCNC's pid, this plant and the snapff feedforward
 * on one thread (examples/linuxcnc/simulated_loop.hal).
 *
 *   loadrt snapff_plant count=N
 *   addf snapff_plant.K.update servo-thread      (after the pid and the force's sum)
 *
 * Pins of snapff_plant.K: force (in [N]), position (out [m]: the output at the next period,
 * after this period's force held over it, what the pid reads then), and the model, read
 * at the first period (the thread's period is the sample time): mass [kg], freq-J [Hz],
 * damping-J, gain-J (J = 0..2; a mode with freq 0 is left out); error (out bit) when the core
 * refuses the model (a message on the HAL console, position 0). */
#include "rtapi.h"
#include "rtapi_app.h"
#include "hal.h"

#include "../core/src/plant.c"
#include "../core/src/status.c"
#include "hal_common.h"

MODULE_AUTHOR("snapff");
MODULE_DESCRIPTION("snapff: the modal plant (rigid body and flexible modes, exact ZOH)");
MODULE_LICENSE("GPL");

static int count = 1;
RTAPI_MP_INT(count, "number of plants");

#define MODES 3

typedef struct {
    hal_float_t *force, *position, *mass;
    hal_float_t *freq[MODES], *damping[MODES], *gain[MODES];
    hal_bit_t *error;
    sf_plant plant;
    int state;          /* 0: not set up, 1: running, -1: refused */
    long period;
    char name[HAL_NAME_LEN + 1];
} plant_t;

static int comp_id;
static plant_t *plants;

static void setup(plant_t *p, long period)
{
    sf_plant_config cfg;
    const double ts = (double)period * 1e-9, mass = *p->mass;
    sf_status st = sf_plant_rigid_block(&cfg.block[0], mass, ts);
    int j;
    cfg.n_blocks = 1;
    for (j = 0; j < MODES && st == SF_OK; ++j)
        if (*p->freq[j] != 0)
            st = sf_plant_mode_block(&cfg.block[cfg.n_blocks++], 6.283185307179586 * *p->freq[j], *p->damping[j],
                                     *p->gain[j] / mass, ts);
    if (st == SF_OK) st = sf_plant_init(&p->plant, &cfg);
    p->period = period;
    if (st == SF_OK) {
        p->state = 1;
    } else {
        p->state = -1;
        rtapi_print_msg(RTAPI_MSG_ERR, "%s: the model is refused by the core (%s): mass %g, modes %g/%g/%g Hz; "
                        "position 0\n", p->name, sf_status_str(st), mass, *p->freq[0], *p->freq[1], *p->freq[2]);
    }
}

static void update(void *arg, long period)
{
    plant_t *p = arg;
    if (p->state == 0) setup(p, period);
    if (p->state == 1 && period != p->period) {
        p->state = -1;
        rtapi_print_msg(RTAPI_MSG_ERR, "%s: the thread's period changed from %ld to %ld ns: stopped\n", p->name,
                        p->period, period);
    }
    if (p->state != 1) {
        *p->position = 0;
        *p->error = 1;
        return;
    }
    /* the force of this period held over it: the output at the next period, which the pid
     * reads then (the position pin is 0, the output at rest, before the first period) */
    sf_plant_step(&p->plant, *p->force);
    *p->position = sf_plant_output(&p->plant);
    *p->error = 0;
}

int rtapi_app_main(void)
{
    int i, j, r;
    comp_id = snapff_hal_start("snapff_plant", count, sizeof *plants, (void **)&plants);
    if (comp_id < 0) return comp_id;
    for (i = 0; i < count; ++i) {
        plant_t *self = &plants[i];
        rtapi_snprintf(self->name, sizeof self->name, "snapff_plant.%d", i);
        self->state = 0;
        SNAPFF_PIN(float, HAL_IN, self->force, "force");
        SNAPFF_PIN(float, HAL_OUT, self->position, "position");
        SNAPFF_PIN(float, HAL_IN, self->mass, "mass");
        for (j = 0; j < MODES; ++j) {
            SNAPFF_PIN(float, HAL_IN, self->freq[j], "freq-%d", j);
            SNAPFF_PIN(float, HAL_IN, self->damping[j], "damping-%d", j);
            SNAPFF_PIN(float, HAL_IN, self->gain[j], "gain-%d", j);
        }
        SNAPFF_PIN(bit, HAL_OUT, self->error, "error");
        if ((r = snapff_hal_export(self->name, update, self, comp_id)) != 0) goto fail;
    }
    r = 0;
fail:
    return snapff_hal_finish(comp_id, r);
}

void rtapi_app_exit(void) { hal_exit(comp_id); }
