/* The case test_single_precision and single_reference share: the paper's move (0.08 m,
 * 0.5 m/s, 10 m/s^2, 2000 m/s^3, 1e6 m/s^4, ts 0.25 ms: 868 samples in double) and the
 * reference axis's Fig. 8 filter (m = 10 kg, delta = -5.348065e-7 kg s^2, eq. 10). */
#ifndef SNAPFF_TEST_SINGLE_CASE_H
#define SNAPFF_TEST_SINGLE_CASE_H

#define SINGLE_CASE_LIMITS {(sf_real)0.08, (sf_real)0.5, (sf_real)10, (sf_real)2000, (sf_real)1e6, (sf_real)0.25e-3}
#define SINGLE_CASE_FF {(sf_real)10, (sf_real)-5.348065e-7, (sf_real)0.25e-3, SF_FF_DIFFERENCE, 0, 0, 0}
#define SINGLE_CASE_PRE 4
#define SINGLE_CASE_POST 1000

#endif
