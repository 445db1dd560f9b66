/* First-order lag y' = (u - y)/tau with the input held over the step: exact solution
 * y(t+h) = u + (y(t) - u) exp(-h/tau). */
#include <math.h>
#include "cw_model.h"
#include "cw_vars.h"

int cw_setup(cw_instance *inst) {
    if (!(inst->r[CW_R_tau] > 0.0)) {
        cw_log(inst, CW_ERROR, "tau = %g: must be > 0", inst->r[CW_R_tau]);
        return CW_ERROR;
    }
    inst->r[CW_R_y] = inst->r[CW_R_y0];
    return CW_OK;
}

int cw_outputs(cw_instance *inst) { (void)inst; return CW_OK; }

int cw_step(cw_instance *inst, double h) {
    double u = inst->r[CW_R_u];
    if (isnan(u)) {
        cw_log(inst, CW_ERROR, "input u is NaN at t = %g", inst->time);
        return CW_ERROR;
    }
    if (inst->r[CW_R_fail_at] >= 0.0 && inst->time + h > inst->r[CW_R_fail_at]) {
        cw_log(inst, CW_ERROR, "failing on purpose in the step from t = %g (fail_at = %g)", inst->time, inst->r[CW_R_fail_at]);
        return CW_ERROR;
    }
    inst->r[CW_R_y] = u + (inst->r[CW_R_y] - u) * exp(-h / inst->r[CW_R_tau]);
    if (inst->r[CW_R_nan_at] >= 0.0 && inst->time + h > inst->r[CW_R_nan_at]) inst->r[CW_R_y] = NAN;
    return CW_OK;
}

void cw_teardown(cw_instance *inst) { (void)inst; }
