/* main of the M4F self-test image: the single-precision case, then the double planner; exit
 * code 0 when both ran and every count was exact. */
#include <stdio.h>

int run_case(void);
int dbl_run_plan(void);   /* selftest_plan.c, renamed with the double library's symbols */

int main(void)
{
    int rc = run_case();
    if (rc == 0) rc = dbl_run_plan();
    printf("exit %d\n", rc);
    return rc;
}
