/* What both HAL modules (snapff_module.c, snapff_plant_module.c) do to start: check count,
 * register the component, take the instances' memory from HAL, and name each instance's pins
 * and its one function "<instance>.update"; and how they end. */
#ifndef SNAPFF_HAL_COMMON_H
#define SNAPFF_HAL_COMMON_H

#include "hal.h"
#include "rtapi.h"

#define SNAPFF_HAL_MAX_COUNT 16

/* hal_init(comp) and count instances of size bytes in *items; returns the component id, or a
 * negative errno with nothing left registered. */
static int snapff_hal_start(const char *comp, int count, size_t size, void **items)
{
    int id;
    if (count < 1 || count > SNAPFF_HAL_MAX_COUNT) {
        rtapi_print_msg(RTAPI_MSG_ERR, "%s: count = %d is out of range: 1 .. %d\n", comp, count,
                        SNAPFF_HAL_MAX_COUNT);
        return -EINVAL;
    }
    id = hal_init(comp);
    if (id < 0) return id;
    *items = hal_malloc((long)((size_t)count * size));
    if (*items == NULL) {
        hal_exit(id);
        return -ENOMEM;
    }
    return id;
}

/* The instance's function "<name>.update", using floating point. */
static int snapff_hal_export(const char *name, void (*update)(void *, long), void *arg, int comp_id)
{
    char fname[HAL_NAME_LEN + 1];
    rtapi_snprintf(fname, sizeof fname, "%s.update", name);
    return hal_export_funct(fname, update, arg, 1, 0, comp_id);
}

/* The end of rtapi_app_main: the component ready (r = 0), or unregistered with r returned. */
static int snapff_hal_finish(int comp_id, int r)
{
    if (r == 0) hal_ready(comp_id);
    else hal_exit(comp_id);
    return r;
}

/* One pin "<name>.<suffix>" of the instance `self` (in scope); r and the label fail too. */
#define SNAPFF_PIN(kind, dir, ptr, fmt, ...)                                                              \
    do {                                                                                                 \
        if ((r = hal_pin_##kind##_newf(dir, &(ptr), comp_id, "%s." fmt, self->name, ##__VA_ARGS__)) != 0) \
            goto fail;                                                                                   \
    } while (0)

#endif
