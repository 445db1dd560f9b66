/* cranewear model interface: what one FMU's C code provides to the shared FMI 2.0 CS wrapper.
 *
 * The wrapper (fmi2_cosim.c) owns the variable storage, the FMI state machine, logging and
 * error statuses.  A model implements the cw_* functions below; cw_refresh and cw_terminate are
 * optional (the wrapper's weak defaults return CW_OK).  Variable slots come from
 * the generated header cw_vars.h (one per FMU, made from the component's variable table):
 *   CW_R_<base>  first slot of a Real variable or array in inst->r, CW_N_<base> its length,
 *   CW_I_<base>  Integer slot in inst->i, CW_B_<base> Boolean slot in inst->b,
 *   CW_S_<base>  String slot in inst->s.
 */
#ifndef CW_MODEL_H
#define CW_MODEL_H

#include <stddef.h>

#define CW_OK 0
#define CW_WARNING 1
#define CW_DISCARD 2
#define CW_ERROR 3

typedef struct cw_instance {
    double *r;             /* Real variables, by slot */
    int *i;                /* Integer variables */
    int *b;                /* Boolean variables (0/1) */
    char **s;              /* String variables (owned by the wrapper, never NULL) */
    double time;           /* current communication point */
    void *model;           /* model-private state, made by cw_setup, freed by cw_teardown */
    const char *instance_name;
    const char *resource_dir; /* local path of the FMU's resources folder, or "" */
    void *wrapper;         /* the wrapper's own data; do not touch */
} cw_instance;

/* Parameters are final: check them, allocate inst->model.  Called once per initialization
 * (and again after fmi2Reset).  Return CW_OK, or CW_ERROR after cw_log() said why. */
int cw_setup(cw_instance *inst);

/* Compute the outputs at inst->time from the state and the current inputs, without advancing
 * (initialization mode, for the master's exchange of initial values). */
int cw_outputs(cw_instance *inst);

/* Advance from inst->time to inst->time + h with the inputs held; leave the outputs at the new
 * time.  The wrapper updates inst->time afterwards. */
int cw_step(cw_instance *inst, double h);

/* Called before the master reads Real, Integer or Boolean values (vr: value references of one
 * type); a model whose outputs are computed lazily (only when read) computes them here.
 * Most return CW_OK at once. */
int cw_refresh(cw_instance *inst, const unsigned int vr[], size_t nvr);

/* fmi2Terminate: the run is over; write files the model promised (for example wear's grid at
 * output_path).  Outputs stay readable afterwards. */
int cw_terminate(cw_instance *inst);

/* Free inst->model (may be NULL after a failed cw_setup). */
void cw_teardown(cw_instance *inst);

/* Log through the FMU's logger callback; status is one of CW_OK .. CW_ERROR. */
void cw_log(cw_instance *inst, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#endif
