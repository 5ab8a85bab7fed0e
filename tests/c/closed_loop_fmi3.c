/*
 * The three FMUs in closed loop through their FMI 3.0 C API, and the same loop through their
 * FMI 2.0 C API, in C.
 *
 * Loads Reference, FtStaController and QuadrotorPlant twice (dlopen, or LoadLibrary on
 * Windows): from the unpacked FMI 2.0 archives (binaries/linux64, win64; aarch64-linux where
 * FMI 2.0 names no folder, see fmi_host.h) and from the unpacked FMI 3.0 archives
 * (binaries/x86_64-linux, x86_64-windows, aarch64-linux). Each run wires every Real input of a component to the output of
 * the same name of another (the FMUs' variable contract: the plant's outputs are the
 * controller's measurement inputs, the reference's outputs its reference inputs, the
 * controller's omega_cmd[i] the plant's inputs), sets the reference to a constant altitude
 * `z.value`, and runs a Gauss–Seidel master: per step t_i = i·h the components step in the
 * order Reference, FtStaController, QuadrotorPlant, each first taking its inputs from the
 * outputs as they are at that moment.
 *
 *   gcc -std=c11 -O2 -g -Wall -Wextra -Werror -I <fmi-sys>/fmi-standard2/headers \
 *       -I <fmi-sys>/fmi-standard3/headers tests/c/closed_loop_fmi3.c -o closed_loop_fmi3 -ldl -lm
 *   ./closed_loop_fmi3 <dir of unpacked FMI 2 FMUs> <dir of unpacked FMI 3 FMUs> <step, s> <stop, s> [trace.csv]
 *
 * With trace.csv, the FMI 3 run's connectors after every step are written there (time first,
 * then `<component>.<name>`, %.17g so the doubles read back exactly), for a comparison with
 * the same loop on another platform (xtask's cross stage). The mingw build runs on Windows
 * x86-64 (under wine), the aarch64 gcc build on Linux aarch64 (under qemu-user).
 *
 * Checks: every call returns OK and nothing is logged at error level, every input of the
 * controller and the plant is wired, the FMI 3 run equals the FMI 2 run bit for bit on every
 * connector at every step (one library, two APIs over one model), and the quadrotor holds the
 * commanded altitude (checked only when the run is longer than the settling time). Prints "PASS name: ..." / "FAIL name: ..." lines; exits 0 only if all pass.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdbool.h>

#include "fmi_host.h" /* checks, the FMI 2 API through dlopen, attribute reading, logger */
#include "fmi3FunctionTypes.h"

/* The FMI 3.0 folder of binaries/ for this platform (FMI 3.0 §2.5.1.1). */
#if defined(_WIN32)
#define FMI3_BINARIES "x86_64-windows"
#elif defined(__aarch64__)
#define FMI3_BINARIES "aarch64-linux"
#else
#define FMI3_BINARIES "x86_64-linux"
#endif

enum { N_COMPONENTS = 3, MAX_PORTS = 512, NAME_SIZE = 128 };

static const char *const COMPONENTS[N_COMPONENTS] = {"Reference", "FtStaController",
                                                     "QuadrotorPlant"};

/* The altitude the reference commands, m, and how closely the loop must hold it once settled:
 * the method drives the altitude error to zero in finite time (the paper's hover settles
 * within 3 s), so after 5 s what remains is rounding and the sampled-data chatter, measured
 * well below 1e-4 m; a wrong wiring, sign or unit leaves an error of centimetres or more. */
static const double Z_COMMAND = 0.5;
static const double Z_TOLERANCE = 1e-3;
static const double SETTLED_AFTER = 5.0;

typedef struct {
    void *library;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *freeInstance;
    fmi3EnterInitializationModeTYPE *enterInitializationMode;
    fmi3ExitInitializationModeTYPE *exitInitializationMode;
    fmi3TerminateTYPE *terminate;
    fmi3SetFloat64TYPE *setFloat64;
    fmi3GetFloat64TYPE *getFloat64;
    fmi3DoStepTYPE *doStep;
} Api3;

static int load_api3(Api3 *api, const char *so_path) {
    api->library = library_open(so_path);
    if (!api->library) {
        fprintf(stderr, "host: loading %s: %s\n", so_path, library_error());
        return 0;
    }
    LOAD(api, instantiate, "fmi3InstantiateCoSimulation");
    LOAD(api, freeInstance, "fmi3FreeInstance");
    LOAD(api, enterInitializationMode, "fmi3EnterInitializationMode");
    LOAD(api, exitInitializationMode, "fmi3ExitInitializationMode");
    LOAD(api, terminate, "fmi3Terminate");
    LOAD(api, setFloat64, "fmi3SetFloat64");
    LOAD(api, getFloat64, "fmi3GetFloat64");
    LOAD(api, doStep, "fmi3DoStep");
    return 1;
}

static void log_message3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                         fmi3String message) {
    LogCounts *counts = env;
    if (status >= fmi3Error) counts->errors++;
    fprintf(stderr, "  [fmi3|%s|%s] %s\n", status_name((fmi2Status)status),
            category ? category : "(null)", message ? message : "(null)");
}

typedef struct {
    char name[NAME_SIZE];
    unsigned vr;
    int input;
    int source; /* global index of the output feeding an input, else -1 */
} Port;

typedef struct {
    int version;
    char *xml;
    Api api2;
    Api3 api3;
    void *instance;
    LogCounts log;
    int first_port, n_ports;
} Component;

typedef struct {
    Component c[N_COMPONENTS];
    Port ports[MAX_PORTS];
    int n_ports;
    int calls_ok;
} Run;

/* The Real inputs and outputs of a description: FMI 2 <ScalarVariable ...><Real .../>, FMI 3
 * <Float64 .../>. */
static void read_ports(Run *run, int k) {
    Component *comp = &run->c[k];
    comp->first_port = run->n_ports;
    const char *open = comp->version == 3 ? "<Float64 " : "<ScalarVariable ";
    char causality[32], vr[32];
    for (const char *p = strstr(comp->xml, open); p; p = strstr(p + 1, open)) {
        if (comp->version == 2) {
            const char *end = strstr(p, "</ScalarVariable>");
            const char *real = strstr(p, "<Real");
            if (!end || !real || real > end) continue;
        }
        if (!tag_attribute(p, "causality", causality, sizeof causality)) continue;
        int input = strcmp(causality, "input") == 0;
        if (!input && strcmp(causality, "output") != 0) continue;
        if (run->n_ports == MAX_PORTS) break;
        Port *port = &run->ports[run->n_ports++];
        tag_attribute(p, "name", port->name, sizeof port->name);
        tag_attribute(p, "valueReference", vr, sizeof vr);
        port->vr = (unsigned)strtoul(vr, NULL, 10);
        port->input = input;
        port->source = -1;
    }
    comp->n_ports = run->n_ports - comp->first_port;
}

static int component_of(const Run *run, int port) {
    for (int k = 0; k < N_COMPONENTS; k++)
        if (port >= run->c[k].first_port && port < run->c[k].first_port + run->c[k].n_ports)
            return k;
    return -1;
}

static void wire(Run *run) {
    for (int i = 0; i < run->n_ports; i++) {
        if (!run->ports[i].input) continue;
        for (int j = 0; j < run->n_ports; j++) {
            if (!run->ports[j].input && component_of(run, j) != component_of(run, i) &&
                strcmp(run->ports[i].name, run->ports[j].name) == 0) {
                run->ports[i].source = j;
            }
        }
    }
}

static void note(Run *run, int status_ok) {
    if (!status_ok) run->calls_ok = 0;
}

static void set_real(Run *run, int k, const unsigned *vr, size_t n, const double *v) {
    Component *c = &run->c[k];
    if (c->version == 2)
        note(run, c->api2.setReal(c->instance, vr, n, v) == fmi2OK);
    else
        note(run, c->api3.setFloat64(c->instance, vr, n, v, n) == fmi3OK);
}

static void get_real(Run *run, int k, const unsigned *vr, size_t n, double *v) {
    Component *c = &run->c[k];
    if (c->version == 2)
        note(run, c->api2.getReal(c->instance, vr, n, v) == fmi2OK);
    else
        note(run, c->api3.getFloat64(c->instance, vr, n, v, n) == fmi3OK);
}

/* Runs the loop through API `version`; fills trace[step * n_ports + port] with every
 * connector after each step. Returns the number of steps run. */
static int run_loop(Run *run, int version, const char *dir, double h, int steps, double *trace) {
    memset(run, 0, sizeof *run);
    run->calls_ok = 1;
    for (int k = 0; k < N_COMPONENTS; k++) {
        Component *c = &run->c[k];
        char path[4096], guid[256];
        c->version = version;
        snprintf(path, sizeof path, "%s/%s/modelDescription.xml", dir, COMPONENTS[k]);
        c->xml = read_file(path);
        if (!c->xml) {
            fprintf(stderr, "host: cannot read %s\n", path);
            return 0;
        }
        const char *root = strstr(c->xml, "<fmiModelDescription");
        if (!root ||
            !tag_attribute(root, version == 3 ? "instantiationToken" : "guid", guid, sizeof guid))
            return 0;
        snprintf(path, sizeof path, "%s/%s/binaries/%s/%s" FMI_LIBRARY_SUFFIX, dir,
                 COMPONENTS[k], version == 3 ? FMI3_BINARIES : FMI_BINARIES, COMPONENTS[k]);
        if (version == 2) {
            if (!load_api(&c->api2, path)) return 0;
            fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, &c->log};
            c->instance = c->api2.instantiate(COMPONENTS[k], fmi2CoSimulation, guid, "", &callbacks,
                                              fmi2False, fmi2False);
            if (!c->instance) return 0;
            note(run, c->api2.setupExperiment(c->instance, fmi2False, 0.0, 0.0, fmi2False, 0.0) ==
                          fmi2OK);
            note(run, c->api2.enterInitializationMode(c->instance) == fmi2OK);
        } else {
            if (!load_api3(&c->api3, path)) return 0;
            c->instance = c->api3.instantiate(COMPONENTS[k], guid, NULL, false, false, false, false,
                                              NULL, 0, &c->log, log_message3, NULL);
            if (!c->instance) return 0;
            note(run, c->api3.enterInitializationMode(c->instance, false, 0.0, 0.0, false, 0.0) ==
                          fmi3OK);
        }
        read_ports(run, k);
    }
    wire(run);
    /* The commanded altitude: a parameter of the reference. */
    long z_value = -1;
    char name[NAME_SIZE], vr[32];
    const char *open = version == 3 ? "<Float64 " : "<ScalarVariable ";
    for (const char *p = strstr(run->c[0].xml, open); p; p = strstr(p + 1, open))
        if (tag_attribute(p, "name", name, sizeof name) && strcmp(name, "z.value") == 0 &&
            tag_attribute(p, "valueReference", vr, sizeof vr))
            z_value = strtol(vr, NULL, 10);
    if (z_value < 0) return 0;
    unsigned z_vr = (unsigned)z_value;
    set_real(run, 0, &z_vr, 1, &Z_COMMAND);
    for (int k = 0; k < N_COMPONENTS; k++) {
        Component *c = &run->c[k];
        note(run, version == 2 ? c->api2.exitInitializationMode(c->instance) == fmi2OK
                               : c->api3.exitInitializationMode(c->instance) == fmi3OK);
    }
    static double value[MAX_PORTS];
    for (int k = 0; k < N_COMPONENTS; k++)
        for (int i = run->c[k].first_port; i < run->c[k].first_port + run->c[k].n_ports; i++)
            if (!run->ports[i].input) get_real(run, k, &run->ports[i].vr, 1, &value[i]);
    int done = 0;
    for (int step = 0; step < steps && run->calls_ok; step++) {
        double t = step * h;
        for (int k = 0; k < N_COMPONENTS; k++) {
            Component *c = &run->c[k];
            for (int i = c->first_port; i < c->first_port + c->n_ports; i++) {
                Port *port = &run->ports[i];
                if (port->input && port->source >= 0) {
                    value[i] = value[port->source];
                    set_real(run, k, &port->vr, 1, &value[i]);
                }
            }
            if (version == 2) {
                note(run, c->api2.doStep(c->instance, t, h, fmi2True) == fmi2OK);
            } else {
                bool event = true, terminate = true, early = true;
                double last = NAN;
                note(run, c->api3.doStep(c->instance, t, h, true, &event, &terminate, &early,
                                         &last) == fmi3OK &&
                              !event && !terminate && !early && last == t + h);
            }
            for (int i = c->first_port; i < c->first_port + c->n_ports; i++)
                if (!run->ports[i].input) get_real(run, k, &run->ports[i].vr, 1, &value[i]);
        }
        memcpy(&trace[(size_t)step * run->n_ports], value, sizeof(double) * run->n_ports);
        done = step + 1;
    }
    for (int k = 0; k < N_COMPONENTS; k++) {
        Component *c = &run->c[k];
        if (version == 2) {
            note(run, c->api2.terminate(c->instance) == fmi2OK);
            c->api2.freeInstance(c->instance);
            library_close(c->api2.library);
        } else {
            note(run, c->api3.terminate(c->instance) == fmi3OK);
            c->api3.freeInstance(c->instance);
            library_close(c->api3.library);
        }
    }
    return done;
}

static int port_index(const Run *run, int k, const char *name) {
    for (int i = run->c[k].first_port; i < run->c[k].first_port + run->c[k].n_ports; i++)
        if (strcmp(run->ports[i].name, name) == 0) return i;
    return -1;
}

int main(int argc, char **argv) {
    if (argc != 5 && argc != 6) {
        fprintf(stderr,
                "usage: %s <FMI 2 FMUs dir> <FMI 3 FMUs dir> <step, s> <stop, s> [trace.csv]\n",
                argv[0]);
        return 2;
    }
    double h = strtod(argv[3], NULL), stop = strtod(argv[4], NULL);
    int steps = (int)lround(stop / h);
    if (!(h > 0) || steps <= 0) {
        fprintf(stderr, "step %s and stop %s: allowed step > 0, stop >= step\n", argv[3], argv[4]);
        return 2;
    }
    static Run runs[2];
    double *trace[2];
    int done[2];
    for (int v = 0; v < 2; v++) {
        trace[v] = calloc((size_t)steps * MAX_PORTS, sizeof(double));
        if (!trace[v]) return 2;
        done[v] = run_loop(&runs[v], v + 2, argv[1 + v], h, steps, trace[v]);
        int errors = 0;
        for (int k = 0; k < N_COMPONENTS; k++) errors += runs[v].c[k].log.errors;
        check(done[v] == steps && runs[v].calls_ok && errors == 0,
              v ? "fmi3 closed loop: every call returned fmi3OK" :
                  "fmi2 closed loop: every call returned fmi2OK",
              "%d of %d steps, %d error message(s)", done[v], steps, errors);
    }
    Run *r = &runs[1];
    int unwired = 0, inputs = 0;
    for (int k = 1; k < N_COMPONENTS; k++)
        for (int i = r->c[k].first_port; i < r->c[k].first_port + r->c[k].n_ports; i++)
            if (r->ports[i].input) {
                inputs++;
                /* Open by design: the externally supplied effectiveness k_ext[i], and the
                 * attitude quaternion q.* (read only with attitude_input = 1; this plant gives
                 * Euler angles). */
                const char *n = r->ports[i].name;
                if (r->ports[i].source < 0 && strncmp(n, "k_ext[", 6) != 0 &&
                    strncmp(n, "q.", 2) != 0) {
                    unwired++;
                    fprintf(stderr, "  unwired input %s.%s\n", COMPONENTS[k], r->ports[i].name);
                }
            }
    check(inputs > 0 && unwired == 0, "fmi3 closed loop: every input wired by name",
          "%d inputs, %d without a source", inputs, unwired);
    int same_layout = runs[0].n_ports == runs[1].n_ports;
    for (int i = 0; same_layout && i < runs[0].n_ports; i++)
        same_layout = strcmp(runs[0].ports[i].name, runs[1].ports[i].name) == 0 &&
                      runs[0].ports[i].vr == runs[1].ports[i].vr;
    long first_difference = -1;
    if (same_layout && done[0] == steps && done[1] == steps) {
        size_t n = (size_t)steps * r->n_ports;
        for (size_t i = 0; i < n && first_difference < 0; i++)
            if (memcmp(&trace[0][i], &trace[1][i], sizeof(double)) != 0)
                first_difference = (long)(i / r->n_ports);
    }
    check(same_layout && done[0] == steps && done[1] == steps && first_difference < 0,
          "fmi3 closed loop equals the fmi2 one bit for bit",
          "%d connectors x %d steps, same names and value references: %s, first differing step %ld",
          r->n_ports, steps, same_layout ? "yes" : "no", first_difference);
    int z = port_index(r, 2, "z");
    int settled = (int)lround(SETTLED_AFTER / h);
    if (steps > settled) {
        double worst = INFINITY;
        if (z >= 0 && done[1] == steps) {
            worst = 0;
            for (int step = settled; step < steps; step++)
                worst = fmax(worst, fabs(trace[1][(size_t)step * r->n_ports + z] - Z_COMMAND));
        }
        check(worst < Z_TOLERANCE, "fmi3 closed loop: altitude held",
              "max |z - %.2f m| = %.3e m for t >= %.0f s (allowed %.0e m)", Z_COMMAND, worst,
              SETTLED_AFTER, Z_TOLERANCE);
    } else {
        printf("note: altitude hold not checked, the run ends before t = %.0f s\n", SETTLED_AFTER);
    }
    if (argc == 6 && done[1] > 0) {
        FILE *out = fopen(argv[5], "w");
        int written = out != NULL;
        if (out) {
            fprintf(out, "time");
            for (int i = 0; i < r->n_ports; i++)
                fprintf(out, ",%s.%s", COMPONENTS[component_of(r, i)], r->ports[i].name);
            for (int step = 0; step < done[1]; step++) {
                fprintf(out, "\n%.17g", (step + 1) * h);
                for (int i = 0; i < r->n_ports; i++)
                    fprintf(out, ",%.17g", trace[1][(size_t)step * r->n_ports + i]);
            }
            fprintf(out, "\n");
            written = fclose(out) == 0;
        }
        check(written, "fmi3 closed loop: trace written", "%s", argv[5]);
    }
    free(trace[0]);
    free(trace[1]);
    for (int v = 0; v < 2; v++)
        for (int k = 0; k < N_COMPONENTS; k++) free(runs[v].c[k].xml);
    printf("%d passed, %d failed\n", n_passed, n_failed);
    return n_failed ? 1 : 0;
}
