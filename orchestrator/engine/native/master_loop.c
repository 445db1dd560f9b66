/* Native inner loop of the fixed-step master: steps FMI 2.0 and 3.0 co-simulation FMUs through
 * their own exported C functions (fmi2DoStep, fmi2GetReal, fmi2SetReal; fmi3DoStep,
 * fmi3GetFloat64, fmi3SetFloat64), passed in as pointers, so it drives any such FMU, not only
 * ours, with scalar Real / Float64 connections, and Boolean connections between FMI 2 FMUs
 * (fmi2GetBoolean / fmi2SetBoolean on a buffer of fmi2Boolean = int, kind ML_BOOLEAN).  An FMI 3 FMU setting terminateSimulation ends
 * the loop after its step (ML_TERMINATED, its lastSuccessfulTime in *end_time).  Gauss-Seidel or Jacobi, values exchanged
 * through preallocated arrays, every exchanged value checked for NaN/Inf, recorded rows
 * written into a caller-owned block.  Returns when done, when the block is full, or at the
 * first failure (instance, status, kind).  With ``timing`` non-NULL it stores the wall time
 * of every doStep (step-major, n_steps x n_inst), for the component benchmark.  No global
 * state.  Communication point k is t0 + k h, computed from k (no accumulated rounding), and
 * t_end exactly at k_end; each step's size is the difference of its two points, so it ends
 * exactly where the next begins and the last one exactly at t_end. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stddef.h>
#include <time.h>

typedef int (*do_step_fn)(void *, double, double, int);
typedef int (*get_real_fn)(void *, const unsigned int *, size_t, double *);
typedef int (*set_real_fn)(void *, const unsigned int *, size_t, const double *);
typedef int (*get_boolean_fn)(void *, const unsigned int *, size_t, int *);
typedef int (*set_boolean_fn)(void *, const unsigned int *, size_t, const int *);
typedef int (*do_step3_fn)(void *, double, double, int, int *, int *, int *, double *);
typedef int (*get_float64_fn)(void *, const unsigned int *, size_t, double *, size_t);
typedef int (*set_float64_fn)(void *, const unsigned int *, size_t, const double *, size_t);

typedef struct {
    void *comp;
    do_step_fn do_step;
    int first_pair;   /* this instance's outgoing connection groups: pairs[first_pair .. +n_pairs) */
    int n_pairs;
    int fmi3;         /* do_step is fmi3DoStep */
} ml_inst;

typedef struct {
    void *src;
    get_real_fn get;
    void *dst;
    set_real_fn set;
    const unsigned int *src_vr;
    const unsigned int *dst_vr;
    double *buf;
    int n;
    int src_inst;
    int dst_inst;
    int src_fmi3;     /* get is fmi3GetFloat64 */
    int dst_fmi3;     /* set is fmi3SetFloat64 */
    int kind;         /* ML_REAL, or ML_BOOLEAN: get / set are fmi2GetBoolean / fmi2SetBoolean, buf an int array */
} ml_pair;

typedef struct {
    void *comp;
    get_real_fn get;
    const unsigned int *vr;
    double *buf;   /* slice of the row */
    int n;
    int inst;
    int fmi3;
} ml_rec;

enum { ML_DONE = 0, ML_BLOCK_FULL = 1, ML_FAILED = 2, ML_TERMINATED = 3 };
enum { FAIL_DOSTEP = 1, FAIL_GET = 2, FAIL_SET = 3, FAIL_NAN = 4, FAIL_RECORD = 5, FAIL_GET_BOOLEAN = 6, FAIL_SET_BOOLEAN = 7 };
enum { ML_REAL = 0, ML_BOOLEAN = 1 };

static int get_reals(void *fn, int fmi3, void *comp, const unsigned int *vr, int n, double *out) {
    return fmi3 ? ((get_float64_fn)fn)(comp, vr, (size_t)n, out, (size_t)n) : ((get_real_fn)fn)(comp, vr, (size_t)n, out);
}

static int set_reals(void *fn, int fmi3, void *comp, const unsigned int *vr, int n, const double *in) {
    return fmi3 ? ((set_float64_fn)fn)(comp, vr, (size_t)n, in, (size_t)n) : ((set_real_fn)fn)(comp, vr, (size_t)n, in);
}

static int exchange(ml_pair *p, int *fail_inst, int *fail_status, int *fail_kind) {
    int st, k;
    if (p->kind == ML_BOOLEAN) { /* no NaN in a Boolean */
        int *flags = (int *)(void *)p->buf;
        st = ((get_boolean_fn)(void *)p->get)(p->src, p->src_vr, (size_t)p->n, flags);
        if (st > 1) { *fail_inst = p->src_inst; *fail_status = st; *fail_kind = FAIL_GET_BOOLEAN; return 0; }
        st = ((set_boolean_fn)(void *)p->set)(p->dst, p->dst_vr, (size_t)p->n, flags);
        if (st > 1) { *fail_inst = p->dst_inst; *fail_status = st; *fail_kind = FAIL_SET_BOOLEAN; return 0; }
        return 1;
    }
    st = get_reals((void *)p->get, p->src_fmi3, p->src, p->src_vr, p->n, p->buf);
    if (st > 1) { *fail_inst = p->src_inst; *fail_status = st; *fail_kind = FAIL_GET; return 0; }
    for (k = 0; k < p->n; k++)
        if (!isfinite(p->buf[k])) { *fail_inst = p->src_inst; *fail_status = k; *fail_kind = FAIL_NAN; return 0; }
    st = set_reals((void *)p->set, p->dst_fmi3, p->dst, p->dst_vr, p->n, p->buf);
    if (st > 1) { *fail_inst = p->dst_inst; *fail_status = st; *fail_kind = FAIL_SET; return 0; }
    return 1;
}

static double point(double t0, double h, long k, long k_end, double t_end) {
    return k >= k_end ? t_end : t0 + (double)k * h;
}

int ml_run(ml_inst *inst, int n_inst, ml_pair *pairs, ml_rec *recs, int n_recs, double *row,
           int row_len, double t0, double h, long k0, long n_steps, long every, int jacobi,
           double *block, long block_rows, long *rows_written, long *steps_done, int *fail_inst,
           int *fail_status, int *fail_kind, double *timing, long k_end, double t_end, double *end_time) {
    long k;
    long rows = 0;
    int i, j, r, st, terminate = 0, terminating = -1;
    *steps_done = 0;
    for (k = 0; k < n_steps; k++) {
        double t = point(t0, h, k0 + k, k_end, t_end);
        double t_next = point(t0, h, k0 + k + 1, k_end, t_end), step = t_next - t;
        for (i = 0; i < n_inst; i++) {
            struct timespec a, b;
            if (timing) clock_gettime(CLOCK_MONOTONIC, &a);
            if (inst[i].fmi3) {
                int event = 0, early = 0;
                double last = t_next;
                terminate = 0;
                st = ((do_step3_fn)(void *)inst[i].do_step)(inst[i].comp, t, step, 1, &event, &terminate, &early, &last);
                if (terminate && st <= 1) { terminating = i; *end_time = early ? last : t_next; }
            } else {
                st = inst[i].do_step(inst[i].comp, t, step, 1);
            }
            if (timing) {
                clock_gettime(CLOCK_MONOTONIC, &b);
                timing[k * n_inst + i] = (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
            }
            if (st > 1) { *fail_inst = i; *fail_status = st; *fail_kind = FAIL_DOSTEP; goto failed; }
            if (terminating >= 0) { *fail_inst = terminating; *rows_written = rows; return ML_TERMINATED; }
            if (!jacobi)
                for (j = inst[i].first_pair; j < inst[i].first_pair + inst[i].n_pairs; j++)
                    if (!exchange(&pairs[j], fail_inst, fail_status, fail_kind)) goto failed;
        }
        if (jacobi)
            for (i = 0; i < n_inst; i++)
                for (j = inst[i].first_pair; j < inst[i].first_pair + inst[i].n_pairs; j++)
                    if (!exchange(&pairs[j], fail_inst, fail_status, fail_kind)) goto failed;
        *steps_done = k + 1;
        if ((k0 + k + 1) % every == 0) {
            for (r = 0; r < n_recs; r++) {
                st = get_reals((void *)recs[r].get, recs[r].fmi3, recs[r].comp, recs[r].vr, recs[r].n, recs[r].buf);
                if (st > 1) { *fail_inst = recs[r].inst; *fail_status = st; *fail_kind = FAIL_RECORD; goto failed; }
            }
            row[0] = t_next;
            for (j = 0; j < row_len; j++) block[rows * row_len + j] = row[j];
            rows++;
            if (rows == block_rows) {
                *rows_written = rows;
                return (k + 1 == n_steps) ? ML_DONE : ML_BLOCK_FULL;
            }
        }
    }
    *rows_written = rows;
    return ML_DONE;
failed:
    *rows_written = rows;
    return ML_FAILED;
}
