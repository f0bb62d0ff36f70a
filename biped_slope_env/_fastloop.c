/* The control loop over many ticks, in C: controller -> torques -> mj_step, the fall checks,
 * and MuJoCo's errors caught.
 *
 * Python calls bse_run once per decision (through ctypes, which releases the GIL); each tick
 * calls the compiled controller (a numba cfunc) on the sensor readings MuJoCo left in
 * d->sensordata, which writes the torques into d->ctrl, then mj_step; every check_every ticks
 * the fall checks of simulation.Simulation.check_fall run on the state (the same arithmetic, the same
 * order). A MuJoCo error must not return into MuJoCo and must not unwind through numba's
 * frames, so a thread-local log handler, installed for the call only, longjmps back here with
 * MuJoCo's message; warnings are counted and their last message kept instead of written to
 * MUJOCO_LOG.TXT. Every pointer comes from Python: nothing here links to MuJoCo.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <setjmp.h>
#include <stdint.h>
#include <string.h>

typedef struct { int level; int topic; char subject[1024]; } log_message;  /* mjLogMessage's head */
typedef void (*log_handler)(const log_message*);
typedef log_handler (*set_handler_fn)(log_handler);
typedef void (*step_fn)(const void*, void*);
typedef int32_t (*tick_fn)(double, double*, double*, double*, double*, int64_t, int64_t*, double*);

typedef struct {
    set_handler_fn set_handler;  /* MuJoCo's _mjPRIVATE_setTlsLogHandler */
    step_fn step;                /* mj_step */
    const void* model;           /* mjModel* */
    void* data;                  /* mjData* */
    tick_fn tick;                /* the controller: returns 1 on a landing */
    double t;                    /* the robot's clock, in and out [s] */
    double dt;                   /* one tick [s] */
    double* sensordata;          /* d->sensordata: q (6), qd (6), touch (4) */
    double* ws;                  /* the controller's workspace */
    int64_t n_ws;
    int64_t* perm;               /* the joint permutation (2 x 6) */
    double* ctrl;                /* d->ctrl: the controller writes its torques here */
    double* tau_log;             /* NULL, or 6 torques per tick run */
    int32_t landed;              /* out: 1 if the call ended on a landing */
    int32_t warnings;            /* out: MuJoCo warnings during the call */
    int32_t fallen;              /* out: the fall check that fired (0: none; FALL_* below) */
    int32_t check_every;         /* the fall checks run every this many ticks of a run ... */
    /* what the fall checks read: the state, MuJoCo's warning counters, the ground */
    double* qpos; int32_t nq;
    double* qvel; int32_t nv;
    int32_t* bad_warnings[3];    /* mjWARN_BADQACC, _BADQPOS, _BADQVEL counters */
    double* body_contacts; int32_t n_body_contacts;
    double* ground_x; double* ground_h; double* ground_tan; int32_t n_ground;
    double fall_hip_height; double fall_tilt;
    char error[1024];            /* out: MuJoCo's error message */
    char warning[1024];          /* out: MuJoCo's last warning */
} bse_ctx;

enum { FALL_NONE = 0, FALL_UNSTABLE = 1, FALL_HIP = 2, FALL_TILT = 3, FALL_BODY = 4 };

static __thread jmp_buf* tls_jump = NULL;
static __thread bse_ctx* tls_ctx = NULL;

static void on_log(const log_message* m) {
    bse_ctx* c = tls_ctx;
    if (m->level >= 3) {  /* mjLOG_ERROR: never return into MuJoCo */
        if (c) {
            strncpy(c->error, m->subject, sizeof(c->error) - 1);
            c->error[sizeof(c->error) - 1] = 0;
        }
        if (tls_jump) longjmp(*tls_jump, 1);
    } else if (m->level == 2 && c) {  /* mjLOG_WARNING */
        strncpy(c->warning, m->subject, sizeof(c->warning) - 1);
        c->warning[sizeof(c->warning) - 1] = 0;
        c->warnings++;
    }
}

/* terrain.Terrain.height: the segment's height at its start plus the rise to x */
static double ground_height(const bse_ctx* c, double x) {
    int32_t lo = 0, hi = c->n_ground;  /* bisect_right(xs, x) */
    while (lo < hi) {
        int32_t mid = (lo + hi) / 2;
        if (x < c->ground_x[mid]) hi = mid; else lo = mid + 1;
    }
    int32_t i = lo - 1;
    if (i < 0) i = 0;
    if (i > c->n_ground - 2) i = c->n_ground - 2;  /* len(tans) - 1: one fewer than the xs */
    return c->ground_h[i] + (x - c->ground_x[i]) * c->ground_tan[i];
}

/* simulation.Simulation.check_fall: which check fires, in its order */
static int32_t fall_check(const bse_ctx* c) {
    double total = 0.0;
    for (int32_t i = 0; i < 3; i++)
        if (*c->bad_warnings[i]) return FALL_UNSTABLE;
    for (int32_t i = 0; i < c->nq; i++) total += c->qpos[i];
    for (int32_t i = 0; i < c->nv; i++) total += c->qvel[i];
    if (!isfinite(total)) return FALL_UNSTABLE;
    double hx = c->qpos[0], hz = c->qpos[1], pitch = c->qpos[2];
    if (hz - ground_height(c, hx) < c->fall_hip_height) return FALL_HIP;
    if (fabs(pitch) > c->fall_tilt) return FALL_TILT;
    for (int32_t i = 0; i < c->n_body_contacts; i++)
        if (c->body_contacts[i] != 0.0) return FALL_BODY;
    return FALL_NONE;
}

/* The fall checks alone, on the state as it is (tests/test_fastloop.py holds them to
 * simulation.Simulation.check_fall, case by case). */
int32_t bse_fall_check(const bse_ctx* c) { return fall_check(c); }

/* Ticks done+1 .. n of a run of n, the fall checks at every check_every-th tick and at the
 * last; stop after a landing or at a fall. Returns the ticks run, or -1 on a MuJoCo error
 * (c->error holds its message; the data is then not to be trusted until reset). */
int32_t bse_run(bse_ctx* c, int32_t done, int32_t n) {
    jmp_buf here;
    jmp_buf* prev_jump = tls_jump;
    bse_ctx* prev_ctx = tls_ctx;
    volatile int32_t k = 0;
    int32_t i;
    log_handler prev = c->set_handler(on_log);
    tls_jump = &here;
    tls_ctx = c;
    c->landed = 0;
    c->fallen = 0;
    c->warnings = 0;
    c->error[0] = 0;
    if (setjmp(here)) {
        c->set_handler(prev);
        tls_jump = prev_jump;
        tls_ctx = prev_ctx;
        return -1;
    }
    double* sd = c->sensordata;
    for (i = done + 1; i <= n; i++) {
        int32_t hit = c->tick(c->t, sd, sd + 6, sd + 12, c->ws, c->n_ws, c->perm, c->ctrl);
        if (c->tau_log) memcpy(c->tau_log + 6 * k, c->ctrl, 6 * sizeof(double));
        c->step(c->model, c->data);
        c->t = c->t + c->dt;
        k++;
        if (hit) c->landed = 1;
        if ((i % c->check_every == 0 || i == n) && (c->fallen = fall_check(c))) break;
        if (hit) break;
    }
    c->set_handler(prev);
    tls_jump = prev_jump;
    tls_ctx = prev_ctx;
    return k;
}

/* The struct's layout, for the check at import (fastloop._check_layout): its size, then each
 * field's offset in declaration order; returns how many numbers it wrote (at most n). */
#include <stddef.h>
#define BSE_FIELDS(X) X(set_handler) X(step) X(model) X(data) X(tick) X(t) X(dt) X(sensordata) \
    X(ws) X(n_ws) X(perm) X(ctrl) X(tau_log) X(landed) X(warnings) X(fallen) X(check_every) \
    X(qpos) X(nq) X(qvel) X(nv) X(bad_warnings) X(body_contacts) X(n_body_contacts) \
    X(ground_x) X(ground_h) X(ground_tan) X(n_ground) X(fall_hip_height) X(fall_tilt) \
    X(error) X(warning)
int64_t bse_layout(int64_t* out, int64_t n) {
    int64_t k = 0;
    if (k < n) out[k++] = (int64_t)sizeof(bse_ctx);
#define BSE_OFFSET(f) if (k < n) out[k++] = (int64_t)offsetof(bse_ctx, f);
    BSE_FIELDS(BSE_OFFSET)
#undef BSE_OFFSET
    return k;
}

/* A Python module of its own only so that the library is built and found like any extension;
 * Python calls bse_run through ctypes. */
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_fastloop",
                                    "The control loop in C (biped_slope_env.fastloop).", -1,
                                    NULL};

PyMODINIT_FUNC PyInit__fastloop(void) { return PyModule_Create(&module); }
