/* Generic host of a CasADi-generated model (docs/ARCHITECTURE.md, "CasADi model convention").
 *
 * The generated code provides ca_check(p) -> code, ca_init(p, u) -> x0,
 * ca_step(x, u, p, h) -> x_next and ca_output(x, u, p) -> y; cw_vars.h gives the slots of
 * p, u, y in the wrapper's Real storage (cw_p_slot, cw_u_slot, cw_y_slot), the state size
 * CW_NX, CW_MAX_STEP and the messages of the parameter checks.  The host splits a
 * communication step into ceil(h / CW_MAX_STEP) equal steps, exactly as the Python oracle
 * (components.casadi_model.CasadiModel.simulate) does.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cw_model.h"
#include "cw_vars.h"
#include "casadi_generated.h"

typedef struct {
    double p[CW_NP > 0 ? CW_NP : 1];
    double u[CW_NU > 0 ? CW_NU : 1];
    double y[CW_NY > 0 ? CW_NY : 1];
    double x[CW_NX > 0 ? CW_NX : 1];
    double xn[CW_NX > 0 ? CW_NX : 1];
    const casadi_real **arg;
    casadi_real **res;
    casadi_int *iw;
    casadi_real *w;
} host;

typedef int (*ca_work_fn)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);

static void grow(ca_work_fn f, casadi_int *na, casadi_int *nr, casadi_int *ni, casadi_int *nw) {
    casadi_int a = 0, r = 0, i = 0, w = 0;
    f(&a, &r, &i, &w);
    if (a > *na) *na = a;
    if (r > *nr) *nr = r;
    if (i > *ni) *ni = i;
    if (w > *nw) *nw = w;
}

static void gather(const cw_instance *inst, const int *slot, int n, double *out) {
    int k;
    for (k = 0; k < n; k++) out[k] = inst->r[slot[k]];
}

static int all_finite(const double *v, int n) {
    int k;
    for (k = 0; k < n; k++)
        if (!isfinite(v[k])) return 0;
    return 1;
}

static int first_nonfinite_input(const host *h) {
    int k;
    for (k = 0; k < CW_NU; k++)
        if (!isfinite(h->u[k])) return k;
    return -1;
}

int cw_setup(cw_instance *inst) {
    host *h;
    casadi_int na = 4, nr = 4, ni = 0, nw = 0;
    double code = 0.0;
    grow(ca_check_work, &na, &nr, &ni, &nw);
    grow(ca_init_work, &na, &nr, &ni, &nw);
    grow(ca_step_work, &na, &nr, &ni, &nw);
    grow(ca_output_work, &na, &nr, &ni, &nw);
    h = (host *)calloc(1, sizeof *h);
    if (!h) return CW_ERROR;
    h->arg = (const casadi_real **)calloc((size_t)na, sizeof *h->arg);
    h->res = (casadi_real **)calloc((size_t)nr, sizeof *h->res);
    h->iw = (casadi_int *)calloc((size_t)(ni > 0 ? ni : 1), sizeof *h->iw);
    h->w = (casadi_real *)calloc((size_t)(nw > 0 ? nw : 1), sizeof *h->w);
    inst->model = h;
    if (!h->arg || !h->res || !h->iw || !h->w) {
        cw_log(inst, CW_ERROR, "out of memory");
        return CW_ERROR;
    }
    gather(inst, cw_p_slot, CW_NP, h->p);
    if (!all_finite(h->p, CW_NP)) {
        cw_log(inst, CW_ERROR, "a parameter is not a finite number");
        return CW_ERROR;
    }
    h->arg[0] = h->p;
    h->res[0] = &code;
    if (ca_check(h->arg, h->res, h->iw, h->w, 0) != 0) return CW_ERROR;
    if (code != 0.0) {
        int k = (int)code;
        cw_log(inst, CW_ERROR, "invalid parameters: %s",
               (k >= 1 && k <= CW_NCHECK) ? cw_check_messages[k - 1] : "unknown check failed");
        return CW_ERROR;
    }
    gather(inst, cw_u_slot, CW_NU, h->u);
    h->arg[0] = h->p;
    h->arg[1] = h->u;
    h->res[0] = h->x;
    if (ca_init(h->arg, h->res, h->iw, h->w, 0) != 0 || !all_finite(h->x, CW_NX)) {
        cw_log(inst, CW_ERROR, "initial state is not finite");
        return CW_ERROR;
    }
    return CW_OK;
}

static int evaluate_outputs(cw_instance *inst, host *h) {
    int k;
    h->arg[0] = h->x;
    h->arg[1] = h->u;
    h->arg[2] = h->p;
    h->res[0] = h->y;
    if (ca_output(h->arg, h->res, h->iw, h->w, 0) != 0) return CW_ERROR;
    for (k = 0; k < CW_NY; k++) {
        if (!isfinite(h->y[k])) {
            cw_log(inst, CW_ERROR, "output %s is not finite at t = %g", cw_y_name[k], inst->time);
            return CW_ERROR;
        }
        inst->r[cw_y_slot[k]] = h->y[k];
    }
    return CW_OK;
}

int cw_outputs(cw_instance *inst) {
    host *h = (host *)inst->model;
    gather(inst, cw_u_slot, CW_NU, h->u);
    return evaluate_outputs(inst, h);
}

int cw_step(cw_instance *inst, double step) {
    host *h = (host *)inst->model;
    int n = 1, k, bad;
    double hs;
    gather(inst, cw_u_slot, CW_NU, h->u);
    bad = first_nonfinite_input(h);
    if (bad >= 0) {
        cw_log(inst, CW_ERROR, "input %s is not finite at t = %g", cw_u_name[bad], inst->time);
        return CW_ERROR;
    }
    if (CW_MAX_STEP > 0.0 && step > CW_MAX_STEP) n = (int)ceil(step / CW_MAX_STEP - 1e-9);
    hs = step / n;
    for (k = 0; k < n; k++) {
        h->arg[0] = h->x;
        h->arg[1] = h->u;
        h->arg[2] = h->p;
        h->arg[3] = &hs;
        h->res[0] = h->xn;
        if (ca_step(h->arg, h->res, h->iw, h->w, 0) != 0) return CW_ERROR;
        memcpy(h->x, h->xn, sizeof h->x);
    }
    if (!all_finite(h->x, CW_NX)) {
        cw_log(inst, CW_ERROR, "the state became non-finite in the step from t = %g", inst->time);
        return CW_ERROR;
    }
    return evaluate_outputs(inst, h);
}



void cw_teardown(cw_instance *inst) {
    host *h = (host *)inst->model;
    if (!h) return;
    free(h->arg);
    free(h->res);
    free(h->iw);
    free(h->w);
    free(h);
    inst->model = NULL;
}
