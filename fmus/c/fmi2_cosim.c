/* The one shared FMI 2.0 Co-Simulation wrapper of cranewear.
 *
 * It owns the variable storage, the FMI state machine (FMI 2.0.4 standard, section 4.2.4),
 * logging and error statuses, and calls the five cw_* functions of the model (cw_model.h).
 * Every fmi2 function is exported; those a co-simulation slave of ours does not support
 * (FMU state, directional derivatives, model-exchange calls) return fmi2Error with a log
 * message.  The per-FMU facts (variable slots, start values, causalities, GUID) come from the
 * generated cw_vars.h with CW_WRAPPER defined.
 */
#define CW_WRAPPER
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "cw_model.h"
#include "cw_vars.h"

enum { ST_INSTANTIATED, ST_INIT, ST_STEP, ST_TERMINATED, ST_ERROR };
enum { CA_PARAMETER = 0, CA_INPUT = 1, CA_OUTPUT = 2, CA_LOCAL = 3 };

#define NVR (CW_NR + CW_NI + CW_NB + CW_NS)
#define VR_I0 (CW_NR)
#define VR_B0 (CW_NR + CW_NI)
#define VR_S0 (CW_NR + CW_NI + CW_NB)

typedef struct {
    cw_instance inst;
    fmi2CallbackFunctions cb;
    char *name;
    char *resources;
    int state;
    int logging_on;
    int set_up;          /* cw_setup has run on the current parameters */
    int outputs_stale;   /* initialization mode: inputs changed since cw_outputs */
    double r[CW_NR > 0 ? CW_NR : 1];
    int i[CW_NI > 0 ? CW_NI : 1];
    int b[CW_NB > 0 ? CW_NB : 1];
    char *s[CW_NS > 0 ? CW_NS : 1];
} wrapper;

static const char *status_category(int status) {
    switch (status) {
    case CW_OK: return "logInfo";
    case CW_WARNING: return "logWarning";
    case CW_DISCARD: return "logDiscard";
    default: return "logError";
    }
}

static void wlog(wrapper *w, int status, const char *fmt, va_list ap) {
    char msg[1024];
    char *p;
    if (!w || !w->cb.logger) return;
    if (status == CW_OK && !w->logging_on) return;
    vsnprintf(msg, sizeof msg, fmt, ap);
    for (p = msg; *p; p++)
        if (*p == '%') *p = '#'; /* the message is passed on as a printf format by some masters */
    w->cb.logger(w->cb.componentEnvironment, w->name, (fmi2Status)status, status_category(status), msg);
}

void cw_log(cw_instance *inst, int status, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    wlog((wrapper *)inst->wrapper, status, fmt, ap);
    va_end(ap);
}

static void say(wrapper *w, int status, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    wlog(w, status, fmt, ap);
    va_end(ap);
}

static fmi2Status fail(wrapper *w, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    wlog(w, CW_ERROR, fmt, ap);
    va_end(ap);
    return fmi2Error;
}

static char *dup_string(const char *s) {
    size_t n = strlen(s ? s : "") + 1;
    char *d = (char *)malloc(n);
    if (d) memcpy(d, s ? s : "", n);
    return d;
}

static int causality_of(fmi2ValueReference vr) {
    return vr < NVR ? cw_causality[vr] : -1;
}

static void load_start_values(wrapper *w) {
    int k;
    for (k = 0; k < CW_NR; k++) w->r[k] = cw_start_r[k];
    for (k = 0; k < CW_NI; k++) w->i[k] = cw_start_i[k];
    for (k = 0; k < CW_NB; k++) w->b[k] = cw_start_b[k];
    for (k = 0; k < CW_NS; k++) {
        free(w->s[k]);
        w->s[k] = dup_string(cw_start_s[k]);
    }
}

/* Run cw_setup if the parameters changed since the last one. */
static fmi2Status ensure_setup(wrapper *w) {
    if (w->set_up) return fmi2OK;
    if (cw_setup(&w->inst) != CW_OK) {
        w->state = ST_ERROR;
        return fail(w, "model setup failed (invalid parameters)");
    }
    w->set_up = 1;
    w->outputs_stale = 1;
    return fmi2OK;
}

static fmi2Status ensure_outputs(wrapper *w) {
    fmi2Status st = ensure_setup(w);
    if (st != fmi2OK) return st;
    if (!w->outputs_stale) return fmi2OK;
    if (cw_outputs(&w->inst) != CW_OK) {
        w->state = ST_ERROR;
        return fail(w, "computing the outputs at t = %g failed", w->inst.time);
    }
    w->outputs_stale = 0;
    return fmi2OK;
}

static void teardown(wrapper *w) {
    if (w->set_up || w->inst.model) cw_teardown(&w->inst);
    w->inst.model = NULL;
    w->set_up = 0;
}

/* Defaults for a model with nothing to do in these calls; a model's own definition wins. */
__attribute__((weak)) int cw_refresh(cw_instance *inst, const unsigned int vr[], size_t nvr) {
    (void)inst;
    (void)vr;
    (void)nvr;
    return CW_OK;
}

__attribute__((weak)) int cw_terminate(cw_instance *inst) {
    (void)inst;
    return CW_OK;
}

/* ---- inquiry and instance life cycle ---------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    wrapper *w = (wrapper *)c;
    (void)nCategories;
    (void)categories;
    if (!w) return fmi2Error;
    w->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

static char *resource_path(fmi2String uri) {
    const char *p = uri ? uri : "";
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
    return dup_string(p);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    wrapper *w;
    (void)visible;
    if (!functions || !functions->logger) return NULL;
    if (fmuType != fmi2CoSimulation || !fmuGUID || strcmp(fmuGUID, CW_GUID) != 0) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logError",
                          fmuType != fmi2CoSimulation
                              ? CW_MODEL_IDENTIFIER " supports co-simulation only"
                              : "GUID does not match this " CW_MODEL_IDENTIFIER " binary");
        return NULL;
    }
    w = (wrapper *)calloc(1, sizeof *w);
    if (!w) return NULL;
    w->cb = *functions;
    w->name = dup_string(instanceName ? instanceName : CW_MODEL_IDENTIFIER);
    w->resources = resource_path(fmuResourceLocation);
    w->logging_on = loggingOn ? 1 : 0;
    w->inst.r = w->r;
    w->inst.i = w->i;
    w->inst.b = w->b;
    w->inst.s = w->s;
    w->inst.instance_name = w->name;
    w->inst.resource_dir = w->resources;
    w->inst.wrapper = w;
    load_start_values(w);
    w->state = ST_INSTANTIATED;
    return w;
}

void fmi2FreeInstance(fmi2Component c) {
    wrapper *w = (wrapper *)c;
    int k;
    if (!w) return;
    teardown(w);
    for (k = 0; k < CW_NS; k++) free(w->s[k]);
    free(w->name);
    free(w->resources);
    free(w);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    wrapper *w = (wrapper *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!w) return fmi2Error;
    if (w->state != ST_INSTANTIATED) return fail(w, "fmi2SetupExperiment is allowed only after instantiation");
    w->inst.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    wrapper *w = (wrapper *)c;
    if (!w) return fmi2Error;
    if (w->state != ST_INSTANTIATED) return fail(w, "fmi2EnterInitializationMode: wrong state");
    w->state = ST_INIT;
    w->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    wrapper *w = (wrapper *)c;
    fmi2Status st;
    if (!w) return fmi2Error;
    if (w->state != ST_INIT) return fail(w, "fmi2ExitInitializationMode: not in initialization mode");
    st = ensure_outputs(w);
    if (st != fmi2OK) return st;
    w->state = ST_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    wrapper *w = (wrapper *)c;
    if (!w) return fmi2Error;
    if (w->state != ST_STEP && w->state != ST_INIT) return fail(w, "fmi2Terminate: wrong state");
    w->state = ST_TERMINATED;
    if (w->set_up && cw_terminate(&w->inst) != CW_OK) return fail(w, "terminating the model failed");
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    wrapper *w = (wrapper *)c;
    if (!w) return fmi2Error;
    teardown(w);
    load_start_values(w);
    w->inst.time = 0.0;
    w->state = ST_INSTANTIATED;
    return fmi2OK;
}

/* ---- getting and setting values ---------------------------------------------------------- */

static fmi2Status check_get(wrapper *w, const fmi2ValueReference vr[], size_t nvr, unsigned lo,
                            unsigned hi, const char *type) {
    size_t k;
    if (!w) return fmi2Error;
    if (w->state == ST_ERROR) return fail(w, "fmi2Get%s: the instance is in the error state", type);
    if (nvr > 0 && !vr) return fail(w, "fmi2Get%s: no value references", type);
    for (k = 0; k < nvr; k++)
        if (vr[k] < lo || vr[k] >= hi) return fail(w, "fmi2Get%s: unknown value reference %u", type, vr[k]);
    if (w->state == ST_INIT) return ensure_outputs(w);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    wrapper *w = (wrapper *)c;
    size_t k;
    fmi2Status st = check_get(w, vr, nvr, 0, CW_NR, "Real");
    if (st != fmi2OK) return st;
    if (w->state == ST_STEP || w->state == ST_TERMINATED) {
        if (w->set_up && cw_refresh(&w->inst, vr, nvr) != CW_OK) return fail(w, "fmi2GetReal: refreshing outputs failed");
    }
    for (k = 0; k < nvr; k++) value[k] = w->r[vr[k]];
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    wrapper *w = (wrapper *)c;
    size_t k;
    fmi2Status st = check_get(w, vr, nvr, VR_I0, VR_B0, "Integer");
    if (st != fmi2OK) return st;
    if ((w->state == ST_STEP || w->state == ST_TERMINATED) && w->set_up && cw_refresh(&w->inst, vr, nvr) != CW_OK)
        return fail(w, "fmi2GetInteger: refreshing outputs failed");
    for (k = 0; k < nvr; k++) value[k] = w->i[vr[k] - VR_I0];
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    wrapper *w = (wrapper *)c;
    size_t k;
    fmi2Status st = check_get(w, vr, nvr, VR_B0, VR_S0, "Boolean");
    if (st != fmi2OK) return st;
    if ((w->state == ST_STEP || w->state == ST_TERMINATED) && w->set_up && cw_refresh(&w->inst, vr, nvr) != CW_OK)
        return fail(w, "fmi2GetBoolean: refreshing outputs failed");
    for (k = 0; k < nvr; k++) value[k] = w->b[vr[k] - VR_B0] ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    wrapper *w = (wrapper *)c;
    size_t k;
    fmi2Status st = check_get(w, vr, nvr, VR_S0, NVR, "String");
    if (st != fmi2OK) return st;
    for (k = 0; k < nvr; k++) value[k] = w->s[vr[k] - VR_S0];
    return fmi2OK;
}

/* May value reference vr (already in range) be set now? */
static fmi2Status check_set_one(wrapper *w, fmi2ValueReference vr, const char *type) {
    int ca = causality_of(vr);
    if (ca == CA_OUTPUT || ca == CA_LOCAL)
        return fail(w, "fmi2Set%s: value reference %u is an output and cannot be set", type, vr);
    if (ca == CA_PARAMETER && w->state != ST_INSTANTIATED && w->state != ST_INIT)
        return fail(w, "fmi2Set%s: value reference %u is a fixed parameter; it cannot be changed after initialization", type, vr);
    return fmi2OK;
}

static fmi2Status check_set(wrapper *w, const fmi2ValueReference vr[], size_t nvr, unsigned lo,
                            unsigned hi, const char *type) {
    size_t k;
    if (!w) return fmi2Error;
    if (w->state == ST_ERROR || w->state == ST_TERMINATED)
        return fail(w, "fmi2Set%s: not allowed in this state", type);
    if (nvr > 0 && !vr) return fail(w, "fmi2Set%s: no value references", type);
    for (k = 0; k < nvr; k++) {
        if (vr[k] < lo || vr[k] >= hi) return fail(w, "fmi2Set%s: unknown value reference %u", type, vr[k]);
        if (check_set_one(w, vr[k], type) != fmi2OK) return fmi2Error;
    }
    return fmi2OK;
}

/* After a successful set: a changed parameter invalidates the setup, an input the outputs. */
static void after_set(wrapper *w, const fmi2ValueReference vr[], size_t nvr) {
    size_t k;
    for (k = 0; k < nvr; k++) {
        if (causality_of(vr[k]) == CA_PARAMETER && w->set_up) teardown(w);
    }
    w->outputs_stale = 1;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    wrapper *w = (wrapper *)c;
    size_t k;
    if (w && w->state == ST_STEP) { /* the hot path: inputs between steps */
        for (k = 0; k < nvr; k++) {
            if (vr[k] >= CW_NR || cw_causality[vr[k]] != CA_INPUT) return check_set(w, vr + k, 1, 0, CW_NR, "Real");
            w->r[vr[k]] = value[k];
        }
        return fmi2OK;
    }
    if (check_set(w, vr, nvr, 0, CW_NR, "Real") != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) w->r[vr[k]] = value[k];
    after_set(w, vr, nvr);
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    wrapper *w = (wrapper *)c;
    size_t k;
    if (check_set(w, vr, nvr, VR_I0, VR_B0, "Integer") != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) w->i[vr[k] - VR_I0] = value[k];
    after_set(w, vr, nvr);
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    wrapper *w = (wrapper *)c;
    size_t k;
    if (check_set(w, vr, nvr, VR_B0, VR_S0, "Boolean") != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) w->b[vr[k] - VR_B0] = value[k] ? 1 : 0;
    after_set(w, vr, nvr);
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    wrapper *w = (wrapper *)c;
    size_t k;
    if (check_set(w, vr, nvr, VR_S0, NVR, "String") != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) {
        char *copy = dup_string(value[k]);
        if (!copy) return fail(w, "fmi2SetString: out of memory");
        free(w->s[vr[k] - VR_S0]);
        w->s[vr[k] - VR_S0] = copy;
    }
    after_set(w, vr, nvr);
    return fmi2OK;
}

/* ---- co-simulation ------------------------------------------------------------------------ */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    wrapper *w = (wrapper *)c;
    int rc;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!w) return fmi2Error;
    if (w->state != ST_STEP) return fail(w, "fmi2DoStep: not in step mode");
    if (!(communicationStepSize > 0.0)) return fail(w, "fmi2DoStep: step size %g must be > 0", communicationStepSize);
    if (fabs(currentCommunicationPoint - w->inst.time) > 1e-9 * (1.0 + fabs(w->inst.time)))
        return fail(w, "fmi2DoStep: communication point %.12g differs from the instance time %.12g",
                    currentCommunicationPoint, w->inst.time);
    w->inst.time = currentCommunicationPoint;
    rc = cw_step(&w->inst, communicationStepSize);
    if (rc == CW_OK || rc == CW_WARNING) {
        w->inst.time = currentCommunicationPoint + communicationStepSize;
        return rc == CW_OK ? fmi2OK : fmi2Warning;
    }
    if (rc == CW_DISCARD) {
        say(w, CW_DISCARD, "fmi2DoStep discarded at t = %g", currentCommunicationPoint);
        return fmi2Discard;
    }
    w->state = ST_ERROR;
    return fail(w, "fmi2DoStep failed at t = %.9g", currentCommunicationPoint);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return fail((wrapper *)c, "fmi2CancelStep: steps are synchronous; nothing to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s;
    (void)value;
    return fail((wrapper *)c, "fmi2GetStatus: not supported (steps are synchronous)");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    wrapper *w = (wrapper *)c;
    if (!w) return fmi2Error;
    if (s == fmi2LastSuccessfulTime && value) {
        *value = w->inst.time;
        return fmi2OK;
    }
    return fail(w, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is supported");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s;
    (void)value;
    return fail((wrapper *)c, "fmi2GetIntegerStatus: not supported");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s;
    (void)value;
    return fail((wrapper *)c, "fmi2GetBooleanStatus: not supported");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    (void)value;
    return fail((wrapper *)c, "fmi2GetStringStatus: not supported");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((wrapper *)c, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((wrapper *)c, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=0)");
}

/* ---- unsupported: FMU state, derivatives, model exchange ---------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return fail((wrapper *)c, "fmi2GetFMUstate: not supported (canGetAndSetFMUstate=false)");
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    (void)s;
    return fail((wrapper *)c, "fmi2SetFMUstate: not supported (canGetAndSetFMUstate=false)");
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return fail((wrapper *)c, "fmi2FreeFMUstate: not supported (canGetAndSetFMUstate=false)");
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    (void)s; (void)size;
    return fail((wrapper *)c, "fmi2SerializedFMUstateSize: not supported (canSerializeFMUstate=false)");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t size) {
    (void)s; (void)b; (void)size;
    return fail((wrapper *)c, "fmi2SerializeFMUstate: not supported (canSerializeFMUstate=false)");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t size, fmi2FMUstate *s) {
    (void)s; (void)b; (void)size;
    return fail((wrapper *)c, "fmi2DeSerializeFMUstate: not supported (canSerializeFMUstate=false)");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vu[], size_t nu,
                                        const fmi2ValueReference vk[], size_t nk,
                                        const fmi2Real dvk[], fmi2Real dvu[]) {
    (void)vu; (void)nu; (void)vk; (void)nk; (void)dvk; (void)dvu;
    return fail((wrapper *)c, "fmi2GetDirectionalDerivative: not supported (providesDirectionalDerivative=false)");
}

#define ME_ONLY(name) return fail((wrapper *)c, #name ": model exchange is not supported by this co-simulation FMU")

fmi2Status fmi2EnterEventMode(fmi2Component c) { ME_ONLY(fmi2EnterEventMode); }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e) { (void)e; ME_ONLY(fmi2NewDiscreteStates); }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { ME_ONLY(fmi2EnterContinuousTimeMode); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet, fmi2Boolean *enter, fmi2Boolean *term) {
    (void)noSet; (void)enter; (void)term;
    ME_ONLY(fmi2CompletedIntegratorStep);
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { (void)t; ME_ONLY(fmi2SetTime); }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) { (void)x; (void)nx; ME_ONLY(fmi2SetContinuousStates); }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real d[], size_t nx) { (void)d; (void)nx; ME_ONLY(fmi2GetDerivatives); }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real e[], size_t ni) { (void)e; (void)ni; ME_ONLY(fmi2GetEventIndicators); }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) { (void)x; (void)nx; ME_ONLY(fmi2GetContinuousStates); }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) { (void)x; (void)nx; ME_ONLY(fmi2GetNominalsOfContinuousStates); }
