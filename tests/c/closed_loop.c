/*
 * The closed loop of an SSP archive run in C through the three FMUs' C ABI, checked against the
 * Rust host's Gauss–Seidel master.
 *
 * Reads an unpacked SSP (SystemStructure.ssd, its bound parameter set resources/<Name>.ssv, and
 * each component's FMU unpacked next to its archive: resources/X.fmu -> resources/X/), loads
 * every FMU with dlopen, binds the parameters (then the `component.variable=value` overrides of
 * the command line), and runs a Gauss–Seidel master of its own: after initialization every
 * connector holds its component's output; per step t_i = i·h the components step in SSD order,
 * each first taking its inputs from the outputs as they are at that moment. After each step it
 * compares every connector with the row of the reference CSV that `rapier-plant ssp ARCHIVE
 * --master gauss-seidel --out CSV` wrote for the same archive and overrides (one row per step:
 * the time at the start of the step, every connector after it); the run lasts as many steps as
 * the CSV has rows.
 *
 *   gcc -std=c11 -O2 -g -Wall -Wextra -Werror -I <fmi-sys>/fmi-standard2/headers \
 *       tests/c/closed_loop.c -o closed_loop -ldl -lm
 *   ./closed_loop [--rel-tol=X] <unpacked SSP> <reference CSV> <step, s> \
 *       [component.variable=value ...]
 *
 * The same source builds for Windows x86-64 (mingw-w64, run under wine) and Linux aarch64 (run
 * under qemu), each loading its platform's libraries from the FMUs (fmi_host.h); --rel-tol
 * replaces the tolerance below for a comparison with a reference from another platform.
 *
 * Prints one line per check ("PASS name: ..." / "FAIL name: ...") and exits 0 only if all pass.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>

#include "fmi_host.h" /* checks, the API through dlopen, model description lookups, logger */

enum { MAX_COMPONENTS = 8, MAX_PORTS = 256, NAME_SIZE = 128 };

/*
 * Both masters call the same FMU binaries with the same values in the same order, so the runs
 * agree to the bit when the floating-point code is the same; measured: identical. The tolerance
 * |c - r| <= 1e-9·max(1, |r|) only admits last-bit differences of math-library variants picked
 * at run time (valgrind's emulated CPU may select another one than the native run), grown over a
 * few thousand steps; a wrong connection, a parameter not bound, or one step of lag moves values
 * by 1e-4 or more within the first steps.
 */
static const double DEFAULT_REL_TOL = 1e-9;

typedef enum { T_REAL, T_INTEGER, T_BOOLEAN } VarType;

typedef struct {
    char name[NAME_SIZE]; /* element name in the SSD */
    char dir[4096];       /* the unpacked FMU */
    char *xml;            /* its modelDescription.xml */
    Api api;
    fmi2Component instance;
    LogCounts log;
} Component;

typedef struct {
    char name[2 * NAME_SIZE]; /* component.connector */
    int component;
    fmi2ValueReference vr;
    VarType type;
    int input;
    int source; /* index of the port feeding an input, else -1 */
    double value;
} Port;

static Component comps[MAX_COMPONENTS];
static int n_comps;
static Port ports[MAX_PORTS];
static int n_ports;

/* The end of the start tag at `tag` ('>' outside quotes), or NULL. */
static const char *tag_end(const char *tag) {
    char quote = 0;
    for (const char *p = tag; *p; p++) {
        if (quote) {
            if (*p == quote) quote = 0;
        } else if (*p == '"' || *p == '\'') {
            quote = *p;
        } else if (*p == '>') {
            return p;
        }
    }
    return NULL;
}

/* Value reference and type of the variable `name` in a model description; 1 if found. */
static int lookup_variable(const char *xml, const char *name, fmi2ValueReference *vr,
                           VarType *type) {
    char buffer[256];
    for (const char *p = strstr(xml, "<ScalarVariable"); p; p = strstr(p + 1, "<ScalarVariable")) {
        if (!tag_attribute(p, "name", buffer, sizeof buffer) || strcmp(buffer, name) != 0) continue;
        if (!tag_attribute(p, "valueReference", buffer, sizeof buffer)) return 0;
        *vr = (fmi2ValueReference)strtoul(buffer, NULL, 10);
        const char *end = tag_end(p);
        if (!end) return 0;
        const char *child = end + 1;
        while (*child == ' ' || *child == '\t' || *child == '\n' || *child == '\r') child++;
        if (strncmp(child, "<Real", 5) == 0) *type = T_REAL;
        else if (strncmp(child, "<Integer", 8) == 0 || strncmp(child, "<Enumeration", 12) == 0)
            *type = T_INTEGER;
        else if (strncmp(child, "<Boolean", 8) == 0) *type = T_BOOLEAN;
        else return 0;
        return 1;
    }
    return 0;
}

static int find_component(const char *name, size_t len) {
    for (int k = 0; k < n_comps; k++)
        if (strlen(comps[k].name) == len && strncmp(comps[k].name, name, len) == 0) return k;
    return -1;
}

static int find_port(const char *name) {
    for (int i = 0; i < n_ports; i++)
        if (strcmp(ports[i].name, name) == 0) return i;
    return -1;
}

/* Sets `value` (text) on `component.variable`; the variable's type in the FMU decides how the
 * text is read. Returns 1 on fmi2OK. */
static int set_parameter(const char *full, const char *text) {
    const char *dot = strchr(full, '.');
    int k = dot ? find_component(full, (size_t)(dot - full)) : -1;
    if (k < 0) {
        fprintf(stderr, "closed_loop: parameter `%s` names no component\n", full);
        return 0;
    }
    fmi2ValueReference vr;
    VarType type;
    if (!lookup_variable(comps[k].xml, dot + 1, &vr, &type)) {
        fprintf(stderr, "closed_loop: component `%s` has no variable `%s`\n", comps[k].name,
                dot + 1);
        return 0;
    }
    const Api *api = &comps[k].api;
    fmi2Component c = comps[k].instance;
    char *rest = NULL;
    switch (type) {
    case T_REAL: {
        const fmi2Real v = strtod(text, &rest);
        return *rest == '\0' && api->setReal(c, &vr, 1, &v) == fmi2OK;
    }
    case T_INTEGER: {
        const fmi2Integer v = (fmi2Integer)strtol(text, &rest, 10);
        return *rest == '\0' && api->setInteger(c, &vr, 1, &v) == fmi2OK;
    }
    case T_BOOLEAN: {
        const int t = strcmp(text, "true") == 0 || strcmp(text, "1") == 0;
        const int f = strcmp(text, "false") == 0 || strcmp(text, "0") == 0;
        const fmi2Boolean v = t ? fmi2True : fmi2False;
        return (t || f) && api->setBoolean(c, &vr, 1, &v) == fmi2OK;
    }
    }
    return 0;
}

/* Loads and instantiates component k from comps[k].dir; 1 on success. */
static int load_component(int k, const char *ssp_dir, const char *source) {
    Component *cp = &comps[k];
    /* resources/X.fmu -> <ssp>/resources/X */
    size_t len = strlen(source);
    if (len < 4 || strcmp(source + len - 4, ".fmu") != 0) return 0;
    snprintf(cp->dir, sizeof cp->dir, "%s/%.*s", ssp_dir, (int)(len - 4), source);
    char path[4400], resources[4400], guid[128], id[128];
    snprintf(path, sizeof path, "%s/modelDescription.xml", cp->dir);
    cp->xml = read_file(path);
    if (!cp->xml) {
        fprintf(stderr, "closed_loop: cannot read %s\n", path);
        return 0;
    }
    const char *root = strstr(cp->xml, "<fmiModelDescription");
    const char *cs = strstr(cp->xml, "<CoSimulation");
    if (!root || !cs || !tag_attribute(root, "guid", guid, sizeof guid) ||
        !tag_attribute(cs, "modelIdentifier", id, sizeof id)) {
        fprintf(stderr, "closed_loop: %s: no guid or modelIdentifier\n", path);
        return 0;
    }
    snprintf(path, sizeof path, "%s/binaries/" FMI_BINARIES "/%s" FMI_LIBRARY_SUFFIX, cp->dir, id);
    if (!load_api(&cp->api, path)) return 0;
    snprintf(resources, sizeof resources, "file://%s/resources", cp->dir);
    cp->log.quiet = 0;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &cp->log};
    cp->instance = cp->api.instantiate(cp->name, fmi2CoSimulation, guid, resources, &callbacks,
                                       fmi2False, fmi2False);
    /* No stop time, as the Rust master (and fmpy). */
    return cp->instance != NULL &&
           cp->api.setupExperiment(cp->instance, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK;
}

/* Reads the SSD: components (loaded and instantiated) and their connectors, connections.
 * Returns the parameter set's path inside the archive in `ssv` (empty if none); 1 on success. */
static int read_ssd(const char *ssp_dir, char *ssv, size_t ssv_size) {
    char path[4200];
    snprintf(path, sizeof path, "%s/SystemStructure.ssd", ssp_dir);
    char *ssd = read_file(path);
    if (!ssd) {
        fprintf(stderr, "closed_loop: cannot read %s\n", path);
        return 0;
    }
    int ok = 1;
    ssv[0] = '\0';
    const char *binding = strstr(ssd, "<ssd:ParameterBinding ");
    if (binding) tag_attribute(binding, "source", ssv, ssv_size);
    for (const char *p = strstr(ssd, "<ssd:Component "); p && ok;
         p = strstr(p + 1, "<ssd:Component ")) {
        if (n_comps == MAX_COMPONENTS) {
            ok = 0;
            break;
        }
        const int k = n_comps++;
        char source[1024];
        ok &= tag_attribute(p, "name", comps[k].name, sizeof comps[k].name) &&
              tag_attribute(p, "source", source, sizeof source);
        ok = ok && load_component(k, ssp_dir, source);
        const char *end = strstr(p, "</ssd:Component>");
        for (const char *c = strstr(p, "<ssd:Connector "); ok && c && end && c < end;
             c = strstr(c + 1, "<ssd:Connector ")) {
            if (n_ports == MAX_PORTS) {
                ok = 0;
                break;
            }
            Port *port = &ports[n_ports++];
            char name[NAME_SIZE], kind[16];
            ok &= tag_attribute(c, "name", name, sizeof name) &&
                  tag_attribute(c, "kind", kind, sizeof kind);
            snprintf(port->name, sizeof port->name, "%s.%s", comps[k].name, name);
            port->component = k;
            port->input = strcmp(kind, "input") == 0;
            port->source = -1;
            port->value = 0.0;
            if (!lookup_variable(comps[k].xml, name, &port->vr, &port->type)) {
                fprintf(stderr, "closed_loop: no variable `%s` in `%s`\n", name, comps[k].name);
                ok = 0;
            }
        }
    }
    for (const char *p = strstr(ssd, "<ssd:Connection "); p && ok;
         p = strstr(p + 1, "<ssd:Connection ")) {
        char se[NAME_SIZE], sc[NAME_SIZE], ee[NAME_SIZE], ec[NAME_SIZE];
        ok &= tag_attribute(p, "startElement", se, sizeof se) &&
              tag_attribute(p, "startConnector", sc, sizeof sc) &&
              tag_attribute(p, "endElement", ee, sizeof ee) &&
              tag_attribute(p, "endConnector", ec, sizeof ec);
        char from[2 * NAME_SIZE + 2], to[2 * NAME_SIZE + 2];
        snprintf(from, sizeof from, "%s.%s", se, sc);
        snprintf(to, sizeof to, "%s.%s", ee, ec);
        const int a = find_port(from), b = find_port(to);
        if (a < 0 || b < 0 || ports[a].input || !ports[b].input) {
            fprintf(stderr, "closed_loop: connection %s -> %s joins no output to an input\n", from,
                    to);
            ok = 0;
        } else {
            ports[b].source = a;
        }
    }
    for (int i = 0; i < n_ports && ok; i++) {
        if (ports[i].input && ports[i].source < 0) {
            fprintf(stderr, "closed_loop: input %s is not connected\n", ports[i].name);
            ok = 0;
        }
    }
    free(ssd);
    return ok && n_comps > 0;
}

/* Binds every parameter of the .ssv; returns the number bound, or -1 on a failure. */
static int bind_ssv(const char *ssp_dir, const char *ssv_path) {
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", ssp_dir, ssv_path);
    char *ssv = read_file(path);
    if (!ssv) {
        fprintf(stderr, "closed_loop: cannot read %s\n", path);
        return -1;
    }
    int n = 0;
    for (const char *p = strstr(ssv, "<ssv:Parameter "); p; p = strstr(p + 1, "<ssv:Parameter ")) {
        char name[2 * NAME_SIZE], value[128];
        const char *v = strstr(p + 1, "<ssv:");
        if (!tag_attribute(p, "name", name, sizeof name) || !v ||
            !tag_attribute(v, "value", value, sizeof value) || !set_parameter(name, value)) {
            fprintf(stderr, "closed_loop: cannot bind a parameter of %s\n", path);
            n = -1;
            break;
        }
        n++;
    }
    free(ssv);
    return n;
}

static int set_inputs(int k) {
    int ok = 1;
    for (int i = 0; i < n_ports; i++) {
        Port *p = &ports[i];
        if (p->component != k || !p->input) continue;
        p->value = ports[p->source].value;
        const Api *api = &comps[k].api;
        fmi2Component c = comps[k].instance;
        if (p->type == T_REAL) {
            ok &= api->setReal(c, &p->vr, 1, &p->value) == fmi2OK;
        } else if (p->type == T_INTEGER) {
            const fmi2Integer v = (fmi2Integer)p->value;
            ok &= api->setInteger(c, &p->vr, 1, &v) == fmi2OK;
        } else {
            const fmi2Boolean v = p->value != 0.0;
            ok &= api->setBoolean(c, &p->vr, 1, &v) == fmi2OK;
        }
    }
    return ok;
}

static int get_outputs(int k) {
    int ok = 1;
    for (int i = 0; i < n_ports; i++) {
        Port *p = &ports[i];
        if (p->component != k || p->input) continue;
        const Api *api = &comps[k].api;
        fmi2Component c = comps[k].instance;
        if (p->type == T_REAL) {
            ok &= api->getReal(c, &p->vr, 1, &p->value) == fmi2OK;
        } else if (p->type == T_INTEGER) {
            fmi2Integer v = 0;
            ok &= api->getInteger(c, &p->vr, 1, &v) == fmi2OK;
            p->value = v;
        } else {
            fmi2Boolean v = fmi2False;
            ok &= api->getBoolean(c, &p->vr, 1, &v) == fmi2OK;
            p->value = v ? 1.0 : 0.0;
        }
    }
    return ok;
}

/* Reads one line of `f` into *line (grown as needed, *size its capacity), as POSIX getline
 * does (Windows' C library has no getline). Returns the line's length, or -1 at the end. */
static long read_line(char **line, size_t *size, FILE *f) {
    size_t len = 0;
    for (;;) {
        if (*size < len + 2) {
            size_t grown = *size ? 2 * *size : 4096;
            char *p = realloc(*line, grown);
            if (!p) return -1;
            *line = p;
            *size = grown;
        }
        if (!fgets(*line + len, (int)(*size - len), f)) return len ? (long)len : -1;
        len += strlen(*line + len);
        if (len > 0 && (*line)[len - 1] == '\n') return (long)len;
    }
}

/* Splits a CSV line in place at commas into `fields`; returns the count. */
static int split_csv(char *line, char **fields, int max) {
    int n = 0;
    line[strcspn(line, "\r\n")] = '\0';
    for (char *p = line; n < max;) {
        fields[n++] = p;
        char *comma = strchr(p, ',');
        if (!comma) break;
        *comma = '\0';
        p = comma + 1;
    }
    return n;
}

int main(int argc, char **argv) {
    double rel_tol = DEFAULT_REL_TOL;
    if (argc > 1 && strncmp(argv[1], "--rel-tol=", 10) == 0) {
        char *rest = NULL;
        rel_tol = strtod(argv[1] + 10, &rest);
        if (*rest != '\0' || !(rel_tol >= 0.0)) {
            fprintf(stderr, "closed_loop: --rel-tol must be a number >= 0, got `%s`\n",
                    argv[1] + 10);
            return 2;
        }
        argv[1] = argv[0];
        argv++;
        argc--;
    }
    if (argc < 4) {
        fprintf(stderr,
                "usage: %s [--rel-tol=X] <unpacked SSP> <reference CSV> <step, s> "
                "[component.variable=value ...]\n",
                argv[0]);
        return 2;
    }
    const char *ssp_dir = argv[1];
    const double h = strtod(argv[3], NULL);
    char ssv[1024];
    int ok = read_ssd(ssp_dir, ssv, sizeof ssv);
    int n_params = ok && ssv[0] ? bind_ssv(ssp_dir, ssv) : 0;
    ok &= n_params >= 0;
    for (int i = 4; i < argc && ok; i++) {
        char full[512];
        snprintf(full, sizeof full, "%s", argv[i]);
        char *eq = strchr(full, '=');
        if (!eq) {
            ok = 0;
            break;
        }
        *eq = '\0';
        ok &= set_parameter(full, eq + 1);
    }
    int n_connections = 0;
    for (int i = 0; i < n_ports; i++) n_connections += ports[i].input;
    check(ok, "closed loop: SSP read, FMUs loaded and instantiated, parameters bound",
          "%d components, %d connections, %d parameters from %s, %d override(s)", n_comps,
          n_connections, n_params, ssv, argc - 4);

    /* The CSV's header: which connector each column holds. */
    FILE *csv = ok ? fopen(argv[2], "r") : NULL;
    char *line = NULL;
    size_t line_size = 0;
    int column_port[MAX_PORTS + 1], n_columns = 0;
    if (ok) {
        char *fields[MAX_PORTS + 1];
        int found = csv && read_line(&line, &line_size, csv) > 0;
        n_columns = found ? split_csv(line, fields, MAX_PORTS + 1) : 0;
        found &= n_columns == n_ports + 1 && strcmp(fields[0], "time") == 0;
        for (int j = 1; j < n_columns && found; j++) {
            column_port[j] = find_port(fields[j]);
            found &= column_port[j] >= 0;
        }
        check(found, "closed loop: the reference CSV has a column for every connector",
              "%s, %d columns", argv[2], n_columns);
        ok &= found;
    }

    if (ok) {
        for (int k = 0; k < n_comps; k++) {
            Component *c = &comps[k];
            ok &= c->api.enterInitializationMode(c->instance) == fmi2OK;
            ok &= c->api.exitInitializationMode(c->instance) == fmi2OK;
        }
        for (int k = 0; k < n_comps; k++) ok &= get_outputs(k);
    }

    /* Gauss–Seidel: components in SSD order, each with the latest outputs. */
    long steps = 0;
    double worst = 0.0, worst_time = 0.0;
    const char *worst_name = "-";
    int finite = 1, rows_ok = 1;
    char *fields[MAX_PORTS + 1];
    while (ok && read_line(&line, &line_size, csv) > 0) {
        const double t = (double)steps * h;
        for (int k = 0; k < n_comps && ok; k++) {
            ok &= set_inputs(k);
            ok &= comps[k].api.doStep(comps[k].instance, t, h, fmi2True) == fmi2OK;
            ok &= get_outputs(k);
        }
        if (!ok) break;
        if (split_csv(line, fields, MAX_PORTS + 1) != n_columns ||
            fabs(strtod(fields[0], NULL) - t) > 1e-12) {
            rows_ok = 0;
            break;
        }
        for (int j = 1; j < n_columns; j++) {
            const double r = strtod(fields[j], NULL);
            const double c = ports[column_port[j]].value;
            if (!isfinite(c)) finite = 0;
            const double d = fabs(c - r) / fmax(1.0, fabs(r));
            if (d > worst || isnan(d)) {
                worst = isnan(d) ? INFINITY : d;
                worst_time = t;
                worst_name = ports[column_port[j]].name;
            }
        }
        steps++;
    }
    int errors = 0;
    for (int k = 0; k < n_comps; k++) errors += comps[k].log.errors;
    check(ok && steps > 0, "closed loop: every FMI call of the C master returned fmi2OK",
          "%ld steps of %g s, %d error message(s)", steps, h, errors);
    check(rows_ok && steps > 0 && finite,
          "closed loop: one CSV row per step at t = i*h, every connector finite", "%ld rows",
          steps);
    check(ok && rows_ok && steps > 0 && worst <= rel_tol,
          "closed loop: every connector equals the Rust Gauss-Seidel master's at every step",
          "max |c - r| / max(1, |r|) = %.3e (tolerance %.0e), at %s, t = %.3f s", worst, rel_tol,
          worst_name, worst_time);

    free(line);
    if (csv) fclose(csv);
    for (int k = 0; k < n_comps; k++) {
        if (comps[k].instance) {
            comps[k].api.terminate(comps[k].instance);
            comps[k].api.freeInstance(comps[k].instance);
        }
        /* The libraries stay loaded until the process ends: QuadrotorPlant and Reference build
         * their variable tables (generated names) on the heap once per process, held by a
         * static; unloading would strand those blocks, which memcheck reports as definitely
         * lost (~90 KB, once per load). Still-reachable blocks at exit are not errors. */
        free(comps[k].xml);
    }
    printf("closed loop: %d passed, %d failed\n", n_passed, n_failed);
    return n_failed == 0 && n_passed > 0 ? 0 : 1;
}
