/* Motion FMU kernel: FEM 9.851 work cycles with jerk-limited travel and hoist references.
 *
 * The C twin of components/motion.py, which is its test oracle and documents the itineraries,
 * the payload sequence, the random rack bins and the duty log (log_moves).  cw_setup builds the whole schedule (every
 * phase of every cycle with its start time and the knots of its S-curves); a step then only
 * moves a cursor to the phase of the requested time and evaluates two 7-segment profiles in
 * closed form (Biagiotti & Melchiorri 2008, section 3.4), the decelerating half mirrored from
 * the target so that the axes arrive exactly.  Expressions are written in the same order as in
 * the Python so that both agree to rounding.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "cw_model.h"
#include "cw_vars.h"

#define INT32_LIMIT 2147483647LL

typedef struct {
    double origin, target, direction; /* m, m, sign of target - origin */
    double jerk, t_jerk, t_accel, t_cruise;
    double duration, a_peak, v1, s1, v2, s2, v3, s3; /* knots of the accelerating half */
} axis_move;

typedef struct {
    double payload; /* kg on the carriage during the phase */
    int cycle;
    axis_move travel, hoist;
} phase;

typedef struct {
    phase *phases;
    double *starts; /* n + 1 start times, s from the start of the run; starts[n] = duration */
    size_t n;
    size_t cursor;
    double t0; /* FMU time at the start of the run */
    double io_x, io_z;
    int end_cycle; /* first_cycle + n_cycles */
    double *log;   /* placement 2: log_rows rows of 2 mode + 1 numbers (positions x, z; unit load) */
    size_t log_rows;
} motion_model;

typedef struct {
    double x, z;
    int n_handlings;
    int handlings[2]; /* +1 pick, -1 drop */
} stop;

/* ---- S-curve (components.motion.s_curve) ------------------------------------------------- */

static void half_profile_knots(axis_move *m) {
    m->a_peak = m->jerk * m->t_jerk;
    m->v1 = 0.5 * m->a_peak * m->t_jerk;
    m->s1 = m->a_peak * m->t_jerk * m->t_jerk / 6.0;
    m->v2 = m->v1 + m->a_peak * m->t_accel;
    m->s2 = m->s1 + m->v1 * m->t_accel + 0.5 * m->a_peak * m->t_accel * m->t_accel;
    m->v3 = m->v2 + m->v1;
    m->s3 = m->s2 + m->v2 * m->t_jerk + m->a_peak * m->t_jerk * m->t_jerk / 3.0;
}

/* Time-optimal rest-to-rest profile within v, a, j: cruise; a but not v reached; a not reached. */
static axis_move make_axis_move(double origin, double target, double v, double a, double j) {
    axis_move m;
    double d = fabs(target - origin);
    m.origin = origin;
    m.target = target;
    m.direction = (double)((target > origin) - (target < origin));
    m.jerk = j;
    if (v * j >= a * a) {
        m.t_jerk = a / j;
        m.t_accel = v / a - a / j;
        if (d < v * (v / a + a / j)) {
            if (d >= 2.0 * a * a * a / (j * j)) {
                m.t_accel = 0.5 * (sqrt(m.t_jerk * m.t_jerk + 4.0 * d / a) - 3.0 * m.t_jerk);
                if (m.t_accel < 0.0) m.t_accel = 0.0;
            } else {
                m.t_jerk = cbrt(d / (2.0 * j));
                m.t_accel = 0.0;
            }
        }
    } else {
        m.t_jerk = sqrt(v / j);
        m.t_accel = 0.0;
        if (d < 2.0 * v * m.t_jerk) m.t_jerk = cbrt(d / (2.0 * j));
    }
    half_profile_knots(&m);
    m.t_cruise = 0.0;
    if (m.v3 > 0.0) {
        m.t_cruise = (d - 2.0 * m.s3) / m.v3;
        if (m.t_cruise < 0.0) m.t_cruise = 0.0;
    }
    m.duration = 4.0 * m.t_jerk + 2.0 * m.t_accel + m.t_cruise;
    return m;
}

/* Position, velocity, acceleration at tau >= 0 after the start (components.motion._axis_state). */
static void axis_state(const axis_move *m, double tau, double *x, double *v, double *a) {
    double th, u, s, vh, ah;
    int decelerating;
    if (tau >= m->duration) {
        *x = m->target;
        *v = 0.0;
        *a = 0.0;
        return;
    }
    decelerating = tau > 0.5 * m->duration;
    th = decelerating ? m->duration - tau : tau;
    if (th < m->t_jerk) {
        u = th;
        s = m->jerk * u * u * u / 6.0;
        vh = 0.5 * m->jerk * u * u;
        ah = m->jerk * u;
    } else if (th < m->t_jerk + m->t_accel) {
        u = th - m->t_jerk;
        s = m->s1 + m->v1 * u + 0.5 * m->a_peak * u * u;
        vh = m->v1 + m->a_peak * u;
        ah = m->a_peak;
    } else if (th < m->t_jerk + m->t_accel + m->t_jerk) {
        u = th - (m->t_jerk + m->t_accel);
        s = m->s2 + m->v2 * u + 0.5 * m->a_peak * u * u - m->jerk * u * u * u / 6.0;
        vh = m->v2 + m->a_peak * u - 0.5 * m->jerk * u * u;
        ah = m->a_peak - m->jerk * u;
    } else {
        u = th - (m->t_jerk + m->t_accel + m->t_jerk);
        s = m->s3 + m->v3 * u;
        vh = m->v3;
        ah = 0.0;
    }
    if (decelerating) {
        *x = m->target - m->direction * s;
        ah = -ah;
    } else {
        *x = m->origin + m->direction * s;
    }
    *v = m->direction * vh;
    *a = m->direction * ah;
}

/* ---- rack positions (components.motion.cycle_random_stream, rack_positions, itinerary) ---- */

static uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static uint64_t next_word(uint64_t *state) {
    *state += 0x9E3779B97F4A7C15ULL;
    return mix64(*state);
}

/* The stops of one cycle and the mass of its unit load (m_load, or the log row's). */
static int itinerary(const cw_instance *inst, const motion_model *m, int cycle, stop stops[6], double *unit_load) {
    const double L = inst->r[CW_R_rack_length], H = inst->r[CW_R_rack_height];
    const int mode = inst->i[CW_I_mode];
    double qx[4], qz[4];
    int k, n = 0;
    *unit_load = inst->r[CW_R_m_load];
    if (inst->i[CW_I_placement] == 2) {
        const double *row = m->log + ((size_t)cycle % m->log_rows) * (size_t)(2 * mode + 1);
        for (k = 0; k < mode; k++) {
            qx[k] = row[2 * k];
            qz[k] = row[2 * k + 1];
        }
        *unit_load = row[2 * mode];
    } else if (inst->i[CW_I_placement] == 0) {
        const double p1x = L / 5.0, p1z = 2.0 * H / 3.0, p2x = 2.0 * L / 3.0, p2z = H / 5.0;
        if (mode == 1) {
            qx[0] = cycle % 2 == 0 ? p1x : p2x;
            qz[0] = cycle % 2 == 0 ? p1z : p2z;
        } else {
            qx[0] = p1x; qz[0] = p1z;
            qx[1] = p2x; qz[1] = p2z;
            qx[2] = p2x; qz[2] = p2z;
            qx[3] = p1x; qz[3] = p1z;
        }
    } else {
        const uint64_t nx = (uint64_t)inst->i[CW_I_n_bins_x], nz = (uint64_t)inst->i[CW_I_n_bins_z];
        uint64_t state = mix64(mix64((uint64_t)(int64_t)inst->i[CW_I_seed]) ^ (uint64_t)(int64_t)cycle);
        for (k = 0; k < mode; k++) {
            uint64_t bx = next_word(&state) % nx;
            uint64_t bz = next_word(&state) % nz;
            qx[k] = ((double)bx + 0.5) * L / (double)nx;
            qz[k] = ((double)bz + 0.5) * H / (double)nz;
        }
    }
#define STOP(X, Z, NH, H0, H1) \
    (stops[n].x = (X), stops[n].z = (Z), stops[n].n_handlings = (NH), stops[n].handlings[0] = (H0), \
     stops[n].handlings[1] = (H1), n++)
    {
        const double io_x = inst->r[CW_R_io_x], io_z = inst->r[CW_R_io_z];
        if (mode == 1) {
            STOP(io_x, io_z, 1, +1, 0);
            STOP(qx[0], qz[0], 1, -1, 0);
            STOP(io_x, io_z, 0, 0, 0);
        } else if (mode == 2) {
            STOP(io_x, io_z, 1, +1, 0);
            STOP(qx[0], qz[0], 1, -1, 0);
            STOP(qx[1], qz[1], 1, +1, 0);
            STOP(io_x, io_z, 1, -1, 0);
        } else {
            STOP(io_x, io_z, 2, +1, +1);
            STOP(qx[0], qz[0], 1, -1, 0);
            STOP(qx[1], qz[1], 1, -1, 0);
            STOP(qx[2], qz[2], 1, +1, 0);
            STOP(qx[3], qz[3], 1, +1, 0);
            STOP(io_x, io_z, 2, -1, -1);
        }
    }
#undef STOP
    return n;
}

static int phases_per_cycle(int mode) { return mode == 1 ? 4 : mode == 2 ? 7 : 13; }

/* ---- setup ------------------------------------------------------------------------------- */

static int check_parameters(cw_instance *inst) {
    static const char *positive[] = {"rack_length", "rack_height", "v_travel", "a_travel",
                                     "j_travel", "v_hoist", "a_hoist", "j_hoist"};
    const int positive_slot[] = {CW_R_rack_length, CW_R_rack_height, CW_R_v_travel, CW_R_a_travel,
                                 CW_R_j_travel, CW_R_v_hoist, CW_R_a_hoist, CW_R_j_hoist};
    static const char *not_negative[] = {"t_handling", "m_load"};
    const int not_negative_slot[] = {CW_R_t_handling, CW_R_m_load};
    static const char *finite[] = {"io_x", "io_z"};
    const int finite_slot[] = {CW_R_io_x, CW_R_io_z};
    const int mode = inst->i[CW_I_mode], placement = inst->i[CW_I_placement];
    const int first = inst->i[CW_I_first_cycle], n = inst->i[CW_I_n_cycles];
    int k, bad = 0;
    if (mode != 1 && mode != 2 && mode != 4) {
        cw_log(inst, CW_ERROR, "parameter mode = %d: must be 1 (single), 2 (double) or 4 (quadruple)", mode);
        bad++;
    }
    if (placement != 0 && placement != 1 && placement != 2) {
        cw_log(inst, CW_ERROR, "parameter placement = %d: must be 0 (FEM points), 1 (random bins) or 2 (duty log)", placement);
        bad++;
    }
    if (first < 0) {
        cw_log(inst, CW_ERROR, "parameter first_cycle = %d: must not be negative", first);
        bad++;
    }
    if (n < 1) {
        cw_log(inst, CW_ERROR, "parameter n_cycles = %d: must be at least 1", n);
        bad++;
    } else if ((long long)first + (long long)n > INT32_LIMIT) {
        cw_log(inst, CW_ERROR, "parameter n_cycles = %d: first_cycle + n_cycles must fit a 32-bit Integer", n);
        bad++;
    }
    if (inst->i[CW_I_n_bins_x] < 1) {
        cw_log(inst, CW_ERROR, "parameter n_bins_x = %d: must be at least 1", inst->i[CW_I_n_bins_x]);
        bad++;
    }
    if (inst->i[CW_I_n_bins_z] < 1) {
        cw_log(inst, CW_ERROR, "parameter n_bins_z = %d: must be at least 1", inst->i[CW_I_n_bins_z]);
        bad++;
    }
    for (k = 0; k < 8; k++) {
        double value = inst->r[positive_slot[k]];
        if (!(isfinite(value) && value > 0.0)) {
            cw_log(inst, CW_ERROR, "parameter %s = %g: must be positive and finite", positive[k], value);
            bad++;
        }
    }
    for (k = 0; k < 2; k++) {
        double value = inst->r[not_negative_slot[k]];
        if (!(isfinite(value) && value >= 0.0)) {
            cw_log(inst, CW_ERROR, "parameter %s = %g: must be finite and not negative", not_negative[k], value);
            bad++;
        }
    }
    for (k = 0; k < 2; k++) {
        double value = inst->r[finite_slot[k]];
        if (!isfinite(value)) {
            cw_log(inst, CW_ERROR, "parameter %s = %g: must be finite", finite[k], value);
            bad++;
        }
    }
    return bad ? CW_ERROR : CW_OK;
}

/* The duty log of placement 2 (components.motion.decode_log): rows separated by ';', in each
 * 2 mode + 1 numbers separated by ',', the positions on the rack face, the unit load >= 0. */
static int parse_log(cw_instance *inst, motion_model *m) {
    const char *text = inst->s[CW_S_log_moves], *p;
    const int mode = inst->i[CW_I_mode], width = 2 * mode + 1;
    const double L = inst->r[CW_R_rack_length], H = inst->r[CW_R_rack_height];
    size_t rows = 1, n;
    int j;
    if (!text || !*text) {
        cw_log(inst, CW_ERROR, "parameter log_moves: placement 2 (duty log) needs at least one cycle, got an empty log");
        return CW_ERROR;
    }
    for (p = text; *p; p++) rows += *p == ';';
    m->log = (double *)malloc(rows * (size_t)width * sizeof *m->log);
    if (!m->log) {
        cw_log(inst, CW_ERROR, "out of memory for a duty log of %zu cycles", rows);
        return CW_ERROR;
    }
    m->log_rows = rows;
    for (p = text, n = 0; n < rows; n++) {
        double *row = m->log + n * (size_t)width;
        for (j = 0; j < width; j++) {
            char *end;
            row[j] = strtod(p, &end);
            if (end == p || !isfinite(row[j]) || *end != (j + 1 < width ? ',' : n + 1 < rows ? ';' : '\0')) {
                cw_log(inst, CW_ERROR, "parameter log_moves: cycle %zu of the log is not %d finite numbers "
                       "separated by ','", n, width);
                return CW_ERROR;
            }
            p = end + (*end != '\0');
        }
        for (j = 0; j < mode; j++) {
            if (!(row[2 * j] >= 0.0 && row[2 * j] <= L && row[2 * j + 1] >= 0.0 && row[2 * j + 1] <= H)) {
                cw_log(inst, CW_ERROR, "parameter log_moves: cycle %zu of the log: position %d (%g, %g) m lies outside "
                       "the rack (0..%g m, 0..%g m)", n, j, row[2 * j], row[2 * j + 1], L, H);
                return CW_ERROR;
            }
        }
        if (row[2 * mode] < 0.0) {
            cw_log(inst, CW_ERROR, "parameter log_moves: cycle %zu of the log: the unit load %g kg is negative", n,
                   row[2 * mode]);
            return CW_ERROR;
        }
    }
    return CW_OK;
}

int cw_setup(cw_instance *inst) {
    motion_model *m;
    const int first = inst->i[CW_I_first_cycle], n_cycles = inst->i[CW_I_n_cycles];
    const double t_handling = inst->r[CW_R_t_handling];
    double start = 0.0;
    size_t k = 0;
    int c;
    cw_teardown(inst);
    if (check_parameters(inst) != CW_OK) return CW_ERROR;
    m = (motion_model *)calloc(1, sizeof *m);
    if (!m) {
        cw_log(inst, CW_ERROR, "out of memory for the motion schedule");
        return CW_ERROR;
    }
    inst->model = m;
    if (inst->i[CW_I_placement] == 2 && parse_log(inst, m) != CW_OK) return CW_ERROR;
    m->n = (size_t)n_cycles * (size_t)phases_per_cycle(inst->i[CW_I_mode]);
    m->phases = (phase *)malloc(m->n * sizeof *m->phases);
    m->starts = (double *)malloc((m->n + 1) * sizeof *m->starts);
    if (!m->phases || !m->starts) {
        cw_log(inst, CW_ERROR, "out of memory for a schedule of %d cycles", n_cycles);
        return CW_ERROR;
    }
    m->t0 = inst->time;
    m->io_x = inst->r[CW_R_io_x];
    m->io_z = inst->r[CW_R_io_z];
    m->end_cycle = first + n_cycles;
    for (c = first; c < m->end_cycle; c++) {
        stop stops[6];
        double m_load;
        int s, h, loads = 0, n_stops = itinerary(inst, m, c, stops, &m_load);
        for (s = 0; s < n_stops; s++) {
            if (s > 0) {
                phase *ph = &m->phases[k];
                double duration;
                ph->payload = loads * m_load;
                ph->cycle = c;
                ph->travel = make_axis_move(stops[s - 1].x, stops[s].x, inst->r[CW_R_v_travel],
                                            inst->r[CW_R_a_travel], inst->r[CW_R_j_travel]);
                ph->hoist = make_axis_move(stops[s - 1].z, stops[s].z, inst->r[CW_R_v_hoist],
                                           inst->r[CW_R_a_hoist], inst->r[CW_R_j_hoist]);
                duration = ph->travel.duration >= ph->hoist.duration ? ph->travel.duration : ph->hoist.duration;
                m->starts[k++] = start;
                start = start + duration;
            }
            for (h = 0; h < stops[s].n_handlings; h++) {
                phase *ph = &m->phases[k];
                ph->payload = loads * m_load;
                ph->cycle = c;
                ph->travel = make_axis_move(stops[s].x, stops[s].x, inst->r[CW_R_v_travel],
                                            inst->r[CW_R_a_travel], inst->r[CW_R_j_travel]);
                ph->hoist = make_axis_move(stops[s].z, stops[s].z, inst->r[CW_R_v_hoist],
                                           inst->r[CW_R_a_hoist], inst->r[CW_R_j_hoist]);
                m->starts[k++] = start;
                start = start + t_handling;
                loads += stops[s].handlings[h];
            }
        }
    }
    m->starts[m->n] = start;
    m->cursor = 0;
    return CW_OK;
}

/* ---- evaluation -------------------------------------------------------------------------- */

/* The references at t (s from the start of the run) reached by a step h (0: none); phase k
 * holds on [starts[k] - e, starts[k+1] - e), e = EVENT_TOLERANCE h (components.motion). */
static void evaluate(cw_instance *inst, double t, double h) {
    motion_model *m = (motion_model *)inst->model;
    double *r = inst->r;
    const phase *ph;
    const double reached = t + CW_CONST_EVENT_TOLERANCE * h;
    double tau;
    if (reached >= m->starts[m->n]) {
        r[CW_R_x_ref] = m->io_x;
        r[CW_R_z_ref] = m->io_z;
        r[CW_R_v_ref] = r[CW_R_a_ref] = r[CW_R_vz_ref] = r[CW_R_az_ref] = r[CW_R_m_payload] = 0.0;
        inst->i[CW_I_cycle] = m->end_cycle;
        inst->b[CW_B_done] = 1;
        return;
    }
    while (m->cursor + 1 < m->n && reached >= m->starts[m->cursor + 1]) m->cursor++;
    while (m->cursor > 0 && reached < m->starts[m->cursor]) m->cursor--;
    ph = &m->phases[m->cursor];
    tau = t - m->starts[m->cursor];
    if (tau < 0.0) tau = 0.0;
    axis_state(&ph->travel, tau, &r[CW_R_x_ref], &r[CW_R_v_ref], &r[CW_R_a_ref]);
    axis_state(&ph->hoist, tau, &r[CW_R_z_ref], &r[CW_R_vz_ref], &r[CW_R_az_ref]);
    r[CW_R_m_payload] = ph->payload;
    inst->i[CW_I_cycle] = ph->cycle;
    inst->b[CW_B_done] = 0;
}

int cw_outputs(cw_instance *inst) {
    motion_model *m = (motion_model *)inst->model;
    evaluate(inst, inst->time - m->t0, 0.0);
    return CW_OK;
}

int cw_step(cw_instance *inst, double h) {
    motion_model *m = (motion_model *)inst->model;
    double t = inst->time + h - m->t0;
    if (isnan(t)) {
        cw_log(inst, CW_ERROR, "motion: step to t = %g (step size %g) is not a number", t, h);
        return CW_ERROR;
    }
    evaluate(inst, t, h);
    return CW_OK;
}



void cw_teardown(cw_instance *inst) {
    motion_model *m = (motion_model *)inst->model;
    if (m) {
        free(m->phases);
        free(m->starts);
        free(m->log);
        free(m);
    }
    inst->model = NULL;
}
