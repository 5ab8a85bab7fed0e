/*
 * A small FMI 2.0 Co-Simulation host in C for FtStaController.fmu: loads the binary with
 * dlopen (LoadLibrary on Windows), finds value references by name in modelDescription.xml, and
 *
 *   1. flies 10 s of closed-loop hover at 1 ms around its own few-line rigid-body plant and
 *      checks that altitude and attitude are held,
 *   2. runs the same hover in four threads at once (instances are independent: each must
 *      reproduce the single-threaded run to the bit),
 *   3. checks a few refusals through the official API (GUID mismatch, illegal call sequence),
 *   4. runs many instantiate / initialize / step / FMU-state / reset / free cycles, so that
 *      valgrind memcheck sees every allocation path of the FMU.
 *
 * Compiled against the official FMI 2.0 headers (fmi2Functions.h, fmi2FunctionTypes.h,
 * fmi2TypesPlatform.h), taken at build time from the fmi-sys crate's sources; `cargo xtask
 * test` builds it, runs it, and runs it again under valgrind. By hand:
 *
 *   gcc -std=c11 -O2 -g -Wall -Wextra -Werror -I <fmi-sys>/fmi-standard2/headers \
 *       tests/c/host.c -o host -ldl -lm -pthread
 *   ./host <unzipped FMU directory> [hover trace CSV]
 *
 * The trace holds every step of the 10 s hover of 1. (the state after the step and the rotor
 * commands, 17 significant digits), so the runs of one FMU built for several platforms (Windows
 * under wine, aarch64 under qemu) can be compared with the native one.
 *
 * Prints one line per check ("PASS name: ..." / "FAIL name: ...") and exits 0 only if all pass.
 * Frames: world z up; body x forward, y left, z up; ZYX Euler angles (roll phi, pitch theta,
 * yaw psi). Units SI.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>

#include "fmi_host.h" /* checks, the API through dlopen, model description lookups, logger */

/* ---------------------------------------------------------------------------------------- */
/* The plant: a rigid body with four rotors (eq. (6) of the paper), ideal motors            */

/* The vehicle the plant simulates (the paper's Table 1 airframe). */
static const double MASS = 0.429, ARM = 0.1785, IX = 2.24e-3, IY = 2.98e-3, IZ = 4.80e-3;
static const double KF = 8.05e-6, KM = 2.42e-7, GRAVITY = 9.81;

typedef struct {
    double pos[3], vel[3];   /* world frame, m and m/s */
    double euler[3];         /* phi, theta, psi, rad */
    double rates[3];         /* p, q, r: body frame, rad/s */
    double omega[4];         /* rotor speeds, rad/s */
} Plant;

/* Advances the plant by dt with rotor speeds `omega` (ideal motors: speed = command). Full
 * rotational dynamics (Euler's equations and the ZYX kinematics), explicit Euler in substeps
 * much finer than the body's time constants. */
static void plant_step(Plant *s, const double omega_cmd[4], double dt) {
    double w2[4];
    for (int i = 0; i < 4; i++) {
        s->omega[i] = omega_cmd[i];
        w2[i] = omega_cmd[i] * omega_cmd[i];
    }
    const double thrust = KF * (w2[0] + w2[1] + w2[2] + w2[3]);
    const double tau[3] = {ARM * KF * (w2[3] - w2[1]), ARM * KF * (w2[0] - w2[2]),
                           KM * (-w2[0] + w2[1] - w2[2] + w2[3])};
    const int substeps = 10;
    const double h = dt / substeps;
    for (int k = 0; k < substeps; k++) {
        const double ph = s->euler[0], th = s->euler[1], ps = s->euler[2];
        const double p = s->rates[0], q = s->rates[1], r = s->rates[2];
        /* body z axis in the world frame: third column of R = Rz(psi) Ry(theta) Rx(phi) */
        const double bz[3] = {cos(ps) * sin(th) * cos(ph) + sin(ps) * sin(ph),
                              sin(ps) * sin(th) * cos(ph) - cos(ps) * sin(ph),
                              cos(th) * cos(ph)};
        for (int i = 0; i < 3; i++) {
            const double acc = bz[i] * thrust / MASS - (i == 2 ? GRAVITY : 0.0);
            s->pos[i] += h * s->vel[i];
            s->vel[i] += h * acc;
        }
        s->euler[0] += h * (p + sin(ph) * tan(th) * q + cos(ph) * tan(th) * r);
        s->euler[1] += h * (cos(ph) * q - sin(ph) * r);
        s->euler[2] += h * ((sin(ph) * q + cos(ph) * r) / cos(th));
        s->rates[0] += h * (tau[0] + (IY - IZ) * q * r) / IX;
        s->rates[1] += h * (tau[1] + (IZ - IX) * r * p) / IY;
        s->rates[2] += h * (tau[2] + (IX - IY) * p * q) / IZ;
    }
}

/* ---------------------------------------------------------------------------------------- */
/* The closed loop                                                                          */

enum { N_INPUTS = 28, N_OUTPUTS = 4 };
static const char *INPUT_NAMES[N_INPUTS] = {
    "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
    "omega_meas[1]", "omega_meas[2]", "omega_meas[3]", "omega_meas[4]",
    "ref.z", "ref.phi", "ref.theta", "ref.psi",
    "ref.z_dot", "ref.phi_dot", "ref.theta_dot", "ref.psi_dot",
    "ref.z_ddot", "ref.phi_ddot", "ref.theta_ddot", "ref.psi_ddot"};
static const char *OUTPUT_NAMES[N_OUTPUTS] = {"omega_cmd[1]", "omega_cmd[2]", "omega_cmd[3]",
                                              "omega_cmd[4]"};

typedef struct {
    const Api *api;
    const char *guid;
    const char *resources;
    fmi2ValueReference in_vr[N_INPUTS], out_vr[N_OUTPUTS], saturated_vr;
    double omega_max;
} Setup;

/* Hover target and start: climb to 0.5 m from a tilted, yawed start at rest. */
static const double Z_REF = 0.5;
static const double START_EULER[3] = {0.1, -0.08, 0.2};

typedef struct {
    const Setup *setup;
    double duration;      /* s */
    double h;             /* communication step, s */
    FILE *trace;          /* if not NULL: one CSV row per step */
    /* results */
    Plant final;
    double max_z_err, max_angle_err; /* over the last half of the run */
    double min_cmd, max_cmd;
    int ok_calls, nan_seen, saturated_late, errors_logged;
} HoverRun;

static void set_inputs(const Plant *s, double *u) {
    for (int i = 0; i < 3; i++) {
        u[i] = s->pos[i];
        u[3 + i] = s->vel[i];
        u[6 + i] = s->euler[i];
        u[9 + i] = s->rates[i];
    }
    for (int i = 0; i < 4; i++) u[12 + i] = s->omega[i];
    u[16] = Z_REF;
    for (int i = 17; i < N_INPUTS; i++) u[i] = 0.0;
}

static void *hover(void *arg) {
    HoverRun *run = arg;
    const Setup *st = run->setup;
    const Api *api = st->api;
    LogCounts counts = {0, 0, 0};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &counts};
    fmi2Component c = api->instantiate("hover", fmi2CoSimulation, st->guid, st->resources,
                                       &callbacks, fmi2False, fmi2False);
    run->ok_calls = c != NULL;
    if (!c) return NULL;

    Plant s;
    memset(&s, 0, sizeof s);
    memcpy(s.euler, START_EULER, sizeof s.euler);
    const double hover_speed = sqrt(MASS * GRAVITY / (4.0 * KF));
    for (int i = 0; i < 4; i++) s.omega[i] = hover_speed;

    double u[N_INPUTS], cmd[N_OUTPUTS];
    int ok = 1;
    ok &= api->setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, run->duration) == fmi2OK;
    ok &= api->enterInitializationMode(c) == fmi2OK;
    set_inputs(&s, u);
    ok &= api->setReal(c, st->in_vr, N_INPUTS, u) == fmi2OK;
    ok &= api->exitInitializationMode(c) == fmi2OK;

    run->max_z_err = run->max_angle_err = 0.0;
    run->min_cmd = INFINITY;
    run->max_cmd = -INFINITY;
    run->nan_seen = run->saturated_late = 0;
    const long n = lround(run->duration / run->h);
    for (long k = 0; k < n && ok; k++) {
        const double t = k * run->h; /* no accumulated rounding: t_k = k·h */
        set_inputs(&s, u);
        ok &= api->setReal(c, st->in_vr, N_INPUTS, u) == fmi2OK;
        ok &= api->doStep(c, t, run->h, fmi2True) == fmi2OK;
        ok &= api->getReal(c, st->out_vr, N_OUTPUTS, cmd) == fmi2OK;
        fmi2Boolean saturated = fmi2False;
        ok &= api->getBoolean(c, &st->saturated_vr, 1, &saturated) == fmi2OK;
        for (int i = 0; i < 4; i++) {
            if (!isfinite(cmd[i])) run->nan_seen = 1;
            if (cmd[i] < run->min_cmd) run->min_cmd = cmd[i];
            if (cmd[i] > run->max_cmd) run->max_cmd = cmd[i];
        }
        plant_step(&s, cmd, run->h);
        if (run->trace) {
            const double row[17] = {(k + 1) * run->h, s.pos[0], s.pos[1], s.pos[2], s.vel[0],
                                    s.vel[1], s.vel[2], s.euler[0], s.euler[1], s.euler[2],
                                    s.rates[0], s.rates[1], s.rates[2], cmd[0], cmd[1], cmd[2],
                                    cmd[3]};
            for (int i = 0; i < 17; i++) fprintf(run->trace, "%.17g,", row[i]);
            fprintf(run->trace, "%d\n", saturated ? 1 : 0);
        }
        if (k >= n / 2) {
            const double ez = fabs(s.pos[2] - Z_REF);
            if (ez > run->max_z_err || isnan(ez)) run->max_z_err = ez;
            for (int i = 0; i < 3; i++) {
                const double ea = fabs(s.euler[i]);
                if (ea > run->max_angle_err || isnan(ea)) run->max_angle_err = ea;
            }
            if (saturated) run->saturated_late = 1;
        }
    }
    ok &= api->terminate(c) == fmi2OK;
    api->freeInstance(c);
    run->ok_calls = ok;
    run->final = s;
    run->errors_logged = counts.errors;
    return NULL;
}

static void test_hover(const Setup *st, FILE *trace) {
    HoverRun run = {.setup = st, .duration = 10.0, .h = 1e-3, .trace = trace};
    if (trace) {
        fprintf(trace, "time,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,omega_cmd_1,omega_cmd_2,"
                       "omega_cmd_3,omega_cmd_4,saturated\n");
    }
    hover(&run);
    check(run.ok_calls, "hover: every FMI call returned fmi2OK", "%d error message(s) logged",
          run.errors_logged);
    check(!run.nan_seen && run.min_cmd >= 0.0 && run.max_cmd <= st->omega_max,
          "hover: omega_cmd finite and within [0, omega_max]", "min %.3f, max %.3f rad/s",
          run.min_cmd, run.max_cmd);
    /*
     * Bounds over t in [5, 10] s. The plant is the rigid body whose inverse the controller's
     * equivalent control computes (the FMU's defaults are the same airframe; only the rotor
     * gyroscopic torque, which cancels at hover, is left out here), so what remains is the
     * error of sampling at 1 ms with a zero-order hold, of order (gain)·h² for super-twisting:
     * measured ~1e-8 m and ~1e-7 rad with today's defaults. 1e-4 m and 1e-4 rad leave a margin
     * of 10^3 or more for other gains or compilers, while a wrong sign, a wrong value
     * reference, an input taken one step late or a missing gravity term miss them by orders of
     * magnitude.
     */
    check(run.max_z_err < 1e-4, "hover: altitude held at 0.5 m (|e| < 1e-4 m for t >= 5 s)",
          "max |z - 0.5| = %.3e m", run.max_z_err);
    check(run.max_angle_err < 1e-4,
          "hover: attitude held at 0 (|angle| < 1e-4 rad for t >= 5 s)",
          "max |phi|, |theta|, |psi| = %.3e rad", run.max_angle_err);
    check(!run.saturated_late, "hover: no rotor limit hit for t >= 5 s", "saturated flag %s",
          run.saturated_late ? "set" : "clear");
    printf("hover figures: max|z-0.5| = %.3e m, max|angle| = %.3e rad over [5, 10] s, "
           "final z = %.6f m\n", run.max_z_err, run.max_angle_err, run.final.pos[2]);
}

/* Four instances in four threads, each flying the same 2 s: independent instances with no
 * shared state must give the sequential result exactly (same code, same inputs: tolerance 0). */
static void test_threads(const Setup *st) {
    enum { N_THREADS = 4 };
    HoverRun alone = {.setup = st, .duration = 2.0, .h = 1e-3};
    hover(&alone);
    HoverRun runs[N_THREADS];
    pthread_t threads[N_THREADS];
    for (int i = 0; i < N_THREADS; i++) {
        runs[i] = (HoverRun){.setup = st, .duration = 2.0, .h = 1e-3};
        pthread_create(&threads[i], NULL, hover, &runs[i]);
    }
    int same = alone.ok_calls;
    for (int i = 0; i < N_THREADS; i++) {
        pthread_join(threads[i], NULL);
        same &= runs[i].ok_calls && memcmp(&runs[i].final, &alone.final, sizeof alone.final) == 0;
    }
    check(same, "threads: 4 concurrent instances reproduce the sequential run bit for bit",
          "final z = %.9f m", alone.final.pos[2]);
}

static void test_refusals(const Setup *st) {
    const Api *api = st->api;
    LogCounts counts = {0, 0, 0};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &counts};
    fmi2Component c = api->instantiate("refusals", fmi2CoSimulation,
                                       "{00000000-0000-0000-0000-000000000000}", st->resources,
                                       &callbacks, fmi2False, fmi2False);
    check(c == NULL && counts.errors > 0, "refusals: a wrong GUID gives NULL and a log line",
          "%s, %d error message(s)", c ? "instantiated" : "NULL", counts.errors);
    if (c) api->freeInstance(c);

    counts.errors = 0;
    c = api->instantiate("refusals", fmi2CoSimulation, st->guid, st->resources, &callbacks,
                         fmi2False, fmi2False);
    if (!c) {
        check(0, "refusals: instantiate", "NULL with the right GUID");
        return;
    }
    fmi2Status status = api->doStep(c, 0.0, 1e-3, fmi2True);
    check(status == fmi2Error && counts.illegal_sequence > 0,
          "refusals: fmi2DoStep before initialization is an illegal call sequence",
          "status %s, %d matching message(s)", status_name(status), counts.illegal_sequence);
    status = api->reset(c);
    check(status == fmi2OK, "refusals: fmi2Reset recovers from the error", "status %s",
          status_name(status));
    api->freeInstance(c);
}

/* Many life cycles, exercising every allocating path: run by itself it checks the calls;
 * under valgrind it is what proves there is no leak and no invalid access. */
static void test_cycles(const Setup *st, int cycles) {
    const Api *api = st->api;
    LogCounts counts = {0, 0, 1};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &counts};
    int ok = 1;
    double u[N_INPUTS], cmd[N_OUTPUTS];
    Plant s;
    memset(&s, 0, sizeof s);
    for (int i = 0; i < 4; i++) s.omega[i] = 360.0;
    set_inputs(&s, u);
    for (int n = 0; n < cycles && ok; n++) {
        char name[32];
        snprintf(name, sizeof name, "cycle-%d", n);
        fmi2Component c = api->instantiate(name, fmi2CoSimulation, st->guid, st->resources,
                                           &callbacks, fmi2False, fmi2False);
        if (!c) {
            ok = 0;
            break;
        }
        ok &= api->setupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK;
        ok &= api->enterInitializationMode(c) == fmi2OK;
        ok &= api->exitInitializationMode(c) == fmi2OK;
        for (int k = 0; k < 5; k++) {
            ok &= api->setReal(c, st->in_vr, N_INPUTS, u) == fmi2OK;
            ok &= api->doStep(c, k * 1e-3, 1e-3, fmi2True) == fmi2OK;
        }
        if (n % 2 == 0) {
            fmi2FMUstate state = NULL, copy = NULL;
            size_t size = 0;
            ok &= api->getFMUstate(c, &state) == fmi2OK;
            ok &= api->serializedFMUstateSize(c, state, &size) == fmi2OK;
            fmi2Byte *blob = malloc(size ? size : 1);
            ok &= api->serializeFMUstate(c, state, blob, size) == fmi2OK;
            ok &= api->deSerializeFMUstate(c, blob, size, &copy) == fmi2OK;
            ok &= api->setFMUstate(c, copy) == fmi2OK;
            /* Re-use of an existing state object for a second get (FMI 2.0 allows it). */
            ok &= api->getFMUstate(c, &state) == fmi2OK;
            ok &= api->freeFMUstate(c, &state) == fmi2OK;
            ok &= api->freeFMUstate(c, &copy) == fmi2OK;
            free(blob);
        }
        if (n % 3 == 0) {
            ok &= api->reset(c) == fmi2OK;
            ok &= api->setupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK;
            ok &= api->enterInitializationMode(c) == fmi2OK;
            ok &= api->exitInitializationMode(c) == fmi2OK;
            ok &= api->doStep(c, 0.0, 1e-3, fmi2True) == fmi2OK;
        }
        ok &= api->getReal(c, st->out_vr, N_OUTPUTS, cmd) == fmi2OK;
        if (n % 5 != 4) ok &= api->terminate(c) == fmi2OK; /* some freed without terminate */
        api->freeInstance(c);
    }
    check(ok && counts.errors == 0, "cycles: instantiate/initialize/step/state/reset/free",
          "%d cycles, %d error message(s)", cycles, counts.errors);
}

int main(int argc, char **argv) {
    if (argc != 2 && argc != 3) {
        fprintf(stderr, "usage: %s <unzipped FMU directory> [hover trace CSV]\n", argv[0]);
        return 2;
    }
    const char *dir = argv[1];
    char path[4096], resources[4200];
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    if (!xml) {
        fprintf(stderr, "host: cannot read %s\n", path);
        return 2;
    }
    Api api;
    snprintf(path, sizeof path, "%s/binaries/" FMI_BINARIES "/FtStaController" FMI_LIBRARY_SUFFIX,
             dir);
    if (!load_api(&api, path)) {
        free(xml);
        return 2;
    }
    snprintf(resources, sizeof resources, "file://%s/resources", dir);

    Setup st = {.api = &api, .resources = resources};
    static char guid[128];
    const char *root = strstr(xml, "<fmiModelDescription");
    int found = root && tag_attribute(root, "guid", guid, sizeof guid);
    st.guid = guid;
    for (int i = 0; i < N_INPUTS; i++) {
        long vr = lookup_vr(xml, INPUT_NAMES[i]);
        found &= vr >= 0;
        st.in_vr[i] = (fmi2ValueReference)vr;
    }
    for (int i = 0; i < N_OUTPUTS; i++) {
        long vr = lookup_vr(xml, OUTPUT_NAMES[i]);
        found &= vr >= 0;
        st.out_vr[i] = (fmi2ValueReference)vr;
    }
    long saturated = lookup_vr(xml, "saturated");
    found &= saturated >= 0;
    st.saturated_vr = (fmi2ValueReference)saturated;
    /* omega_max from its start value: the bound the FMU promises for omega_cmd */
    st.omega_max = NAN;
    for (const char *p = strstr(xml, "<ScalarVariable"); p; p = strstr(p + 1, "<ScalarVariable")) {
        char name[64], start[64];
        if (tag_attribute(p, "name", name, sizeof name) && strcmp(name, "omega_max") == 0) {
            const char *real = strstr(p, "<Real");
            if (real && tag_attribute(real, "start", start, sizeof start))
                st.omega_max = strtod(start, NULL);
        }
    }
    found &= isfinite(st.omega_max);
    free(xml);
    check(found, "model description: GUID and every value reference found by name",
          "guid %s, omega_max %.1f rad/s", guid, st.omega_max);
    FILE *trace = NULL;
    if (found && argc == 3) {
        trace = fopen(argv[2], "w");
        check(trace != NULL, "hover trace: file opened", "%s", argv[2]);
        found = trace != NULL;
    }
    if (found) {
        test_hover(&st, trace);
        if (trace) fclose(trace);
        test_threads(&st);
        test_refusals(&st);
        test_cycles(&st, 200);
    }
    library_close(api.library);
    printf("c host: %d passed, %d failed\n", n_passed, n_failed);
    return n_failed == 0 && n_passed > 0 ? 0 : 1;
}
