/* The least time of a jerk-limited move from a state to rest (least_time.c); not part of the
 * public API (sf_plan_least_time is). */
#ifndef SNAPFF_LEAST_TIME_H
#define SNAPFF_LEAST_TIME_H

/* From velocity v0 and acceleration a0 over D to rest, |v| <= V, |a| <= A, |j| <= J: the least
 * time, in the units of the arguments; -1 where the bounds cannot be kept from the start
 * (|v0| > V, |a0| > A, or braking the acceleration at once passes V) or an argument is not
 * finite or a bound not positive. */
double sf__least_time(double D, double v0, double a0, double V, double A, double J);

/* .. for a target anywhere within dd of D, about: the least time at D, or, where D is within
 * 1e6 dd of the fastest stop's end, that stop's time. There the least time has a kink (it
 * grows as the cube root of the distance from it), so that a rounding of the start or of
 * the target by dd changes it by far more than dd: a plan through states rounded to the
 * sample grid can come out (by 1e-5 samples, Table I at 3rd order) under the least time of
 * the states' values. Elsewhere it is smooth, and a relative slack covers the rounding. */
double sf__least_time_near(double D, double dd, double v0, double a0, double V, double A, double J);

/* .. and its profile: up to 7 phases of jerk jerk[i] (+-J or 0) for len[i]; their count, 0
 * where sf__least_time is -1. The cruise at V (where there is one) comes where the
 * acceleration passes 0. */
int sf__least_profile(double D, double v0, double a0, double V, double A, double J, double *jerk, double *len);

/* .. both at once, from one solve: the profile (its count) and, into *t_near (where not NULL),
 * sf__least_time_near's time */
int sf__least_profile_near(double D, double dd, double v0, double a0, double V, double A, double J, double *jerk,
                           double *len, double *t_near);

/* .. to rest anywhere (a stop) */
double sf__least_stop_time(double v0, double a0, double V, double A, double J);

/* .. and its profile, as sf__least_profile's: up to 3 phases */
int sf__least_stop_profile(double v0, double a0, double V, double A, double J, double *jerk, double *len);

/* 4th order, from velocity v0, acceleration a0 and jerk j0 over D to rest, |v| <= V, |a| <= A,
 * |j| <= J, |s| <= S: a lower bound on the least time (least_time.c: the larger of the least
 * time with the velocity free and, where the move cruises, that of the changes to V and back;
 * not proven, checked against the LP); -1 where |v0| > V, |a0| > A, |j0| > J or the
 * acceleration that braking the jerk at once leaves passes A (a start whose velocity must
 * pass V is not refused here: the planner refuses it), an argument is not finite
 * or a bound not positive, or D is within 1e6 dd of the fastest stop's end (the kink of
 * sf__least_time_near: there the stop's least time is the bound) */
double sf__least_time4_near(double D, double dd, double v0, double a0, double j0, double V, double A, double J,
                            double S);

/* .. and the profile whose time it is, up to 16 segments of snap snap[i] (+-S or 0) for len[i]:
 * the first arc (the acceleration's fastest raise toward +A in the sooner frame) and the
 * fastest stop, or the fastest change to V, the cruise and the fastest stop from V; their
 * count, 0 where there is no bound or the velocity-free profile passes V; the bound into *t */
int sf__least_profile4_near(double D, double dd, double v0, double a0, double j0, double V, double A, double J,
                            double S, double *snap, double *len, double *t);

#endif
