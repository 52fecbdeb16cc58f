/*
 * Memory check of the FMU library from C, for valgrind and AddressSanitizer
 * (tests/memory_check.sh runs it): no leak and no invalid access over many
 * instance life cycles and FMU-state round trips, on both FMUs.
 *
 * 1. `cycles` times per FMU: fmi2Instantiate, parameters, fmi2SetupExperiment,
 *    initialization, a few fmi2DoStep with inputs, getters, every 7th cycle a
 *    refused call (an unknown value reference, logged) and fmi2Reset with a
 *    second initialization, every 5th cycle with debug logging on (so the
 *    logger receives formatted messages), fmi2Terminate, fmi2FreeInstance.
 * 2. `states` times per FMU on one running instance: fmi2GetFMUstate (new and
 *    into an existing state), fmi2SerializedFMUstateSize, fmi2SerializeFMUstate,
 *    fmi2DeSerializeFMUstate (new and into an existing state), fmi2SetFMUstate,
 *    a step, a refused corrupt (truncated) state, fmi2FreeFMUstate; every 100th
 *    state is left for fmi2FreeInstance to free.
 * 3. Refused instantiations (wrong GUID, Model Exchange) and calls with a
 *    NULL instance.
 *
 * Usage: memory_check <GUID of MRDamper> <GUID of QuarterCar> <cycles> <states>
 * Prints "memory_check: ok ..." and exits 0 if every status was as expected.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_runtime_fmi2.h"

static long messages = 0;
static long calls = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    (void)env;
    (void)instance;
    (void)status;
    (void)category;
    messages++;
}

static void *allocate(size_t n, size_t size) { return calloc(n, size); }

static const fmi2CallbackFunctions callbacks = {logger, allocate, free, NULL, NULL};

static int failures = 0;

static void expect(fmi2Status got, fmi2Status want, const char *what, long k) {
    calls++;
    if (got != want) {
        if (failures++ < 10) {
            fprintf(stderr, "memory_check: %s (cycle %ld) returned %d, expected %d\n", what, k, (int)got, (int)want);
        }
    }
}

struct model {
    const char *name;
    const char *guid;
    fmi2ValueReference inputs[2];
    fmi2ValueReference outputs[4];
    fmi2ValueReference parameter;
    fmi2Real parameter_value;
};

static fmi2Component instantiate(const struct model *m, fmi2Boolean logging) {
    calls++;
    return fmi2Instantiate(m->name, fmi2CoSimulation, m->guid, "file:///tmp/resources", &callbacks, fmi2False,
                           logging);
}

static void initialize(const struct model *m, fmi2Component c, long k) {
    fmi2Real p = m->parameter_value;
    expect(fmi2SetReal(c, &m->parameter, 1, &p), fmi2OK, "fmi2SetReal(parameter)", k);
    expect(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK, "fmi2SetupExperiment", k);
    expect(fmi2EnterInitializationMode(c), fmi2OK, "fmi2EnterInitializationMode", k);
    fmi2Real u[2] = {0.01, 0.5};
    expect(fmi2SetReal(c, m->inputs, 2, u), fmi2OK, "fmi2SetReal(inputs)", k);
    expect(fmi2ExitInitializationMode(c), fmi2OK, "fmi2ExitInitializationMode", k);
}

static double step(const struct model *m, fmi2Component c, double t, long k) {
    fmi2Real u[2] = {0.05 * (double)(k % 5), 0.3}, y[4];
    expect(fmi2SetReal(c, m->inputs, 2, u), fmi2OK, "fmi2SetReal(inputs)", k);
    expect(fmi2DoStep(c, t, 1e-3, fmi2True), fmi2OK, "fmi2DoStep", k);
    expect(fmi2GetReal(c, m->outputs, 4, y), fmi2OK, "fmi2GetReal", k);
    /* The coupling aids: input derivatives, directional and output derivatives. */
    fmi2Integer order[2] = {1, 1};
    fmi2Real rate[2] = {0.2, -0.1}, seed[2] = {1.0, 0.5}, dy[4];
    expect(fmi2SetRealInputDerivatives(c, m->inputs, 2, order, rate), fmi2OK, "fmi2SetRealInputDerivatives", k);
    expect(fmi2GetDirectionalDerivative(c, m->outputs, 2, m->inputs, 2, seed, dy), fmi2OK,
           "fmi2GetDirectionalDerivative", k);
    expect(fmi2GetRealOutputDerivatives(c, m->outputs, 2, order, dy), fmi2OK, "fmi2GetRealOutputDerivatives", k);
    return t + 1e-3;
}

static void life_cycles(const struct model *m, long cycles) {
    for (long k = 0; k < cycles; k++) {
        fmi2Component c = instantiate(m, k % 5 == 0);
        if (c == NULL) {
            fprintf(stderr, "memory_check: %s: fmi2Instantiate failed\n", m->name);
            failures++;
            return;
        }
        if (k % 5 == 0) {
            fmi2String all[] = {"logAll"};
            expect(fmi2SetDebugLogging(c, fmi2True, 1, all), fmi2OK, "fmi2SetDebugLogging", k);
        }
        initialize(m, c, k);
        double t = 0.0;
        for (int s = 0; s < 3; s++) t = step(m, c, t, k);
        if (k % 7 == 0) {
            fmi2ValueReference unknown = 99999;
            fmi2Real value;
            expect(fmi2GetReal(c, &unknown, 1, &value), fmi2Error, "fmi2GetReal(unknown)", k);
            expect(fmi2DoStep(c, t, 1e-3, fmi2False), fmi2Error, "fmi2DoStep in Error", k);
            expect(fmi2Reset(c), fmi2OK, "fmi2Reset", k);
            initialize(m, c, k);
            t = step(m, c, 0.0, k);
        }
        fmi2Real last;
        expect(fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &last), fmi2OK, "fmi2GetRealStatus", k);
        fmi2Status ignored;
        expect(fmi2GetStatus(c, fmi2DoStepStatus, &ignored), fmi2Discard, "fmi2GetStatus", k);
        expect(fmi2Terminate(c), fmi2OK, "fmi2Terminate", k);
        fmi2FreeInstance(c);
        calls++;
    }
}

static void state_cycles(const struct model *m, long states) {
    fmi2Component c = instantiate(m, fmi2False);
    if (c == NULL) {
        failures++;
        return;
    }
    initialize(m, c, 0);
    double t = step(m, c, 0.0, 0);
    fmi2FMUstate kept = NULL;
    for (long k = 0; k < states; k++) {
        fmi2FMUstate s = NULL, copy = NULL;
        expect(fmi2GetFMUstate(c, &s), fmi2OK, "fmi2GetFMUstate", k);
        t = step(m, c, t, k);
        /* Into the existing state. */
        expect(fmi2GetFMUstate(c, &s), fmi2OK, "fmi2GetFMUstate(existing)", k);
        size_t size = 0;
        expect(fmi2SerializedFMUstateSize(c, s, &size), fmi2OK, "fmi2SerializedFMUstateSize", k);
        fmi2Byte *bytes = malloc(size);
        expect(fmi2SerializeFMUstate(c, s, bytes, size), fmi2OK, "fmi2SerializeFMUstate", k);
        expect(fmi2DeSerializeFMUstate(c, bytes, size, &copy), fmi2OK, "fmi2DeSerializeFMUstate", k);
        /* Into the existing copy. */
        expect(fmi2DeSerializeFMUstate(c, bytes, size, &copy), fmi2OK, "fmi2DeSerializeFMUstate(existing)", k);
        expect(fmi2SetFMUstate(c, copy), fmi2OK, "fmi2SetFMUstate", k);
        t = step(m, c, t, k);
        if (k % 10 == 0) {
            /* A truncated state is refused; the good one recovers. */
            fmi2FMUstate bad = NULL;
            expect(fmi2DeSerializeFMUstate(c, bytes, size / 2, &bad), fmi2Error, "fmi2DeSerializeFMUstate(cut)",
                   k);
            expect(fmi2SetFMUstate(c, s), fmi2OK, "fmi2SetFMUstate(recover)", k);
            /* s was saved before the last step: continue from its time. */
            fmi2Real last;
            expect(fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &last), fmi2OK, "fmi2GetRealStatus", k);
            t = last;
        }
        free(bytes);
        expect(fmi2FreeFMUstate(c, &copy), fmi2OK, "fmi2FreeFMUstate", k);
        if (k % 100 == 0) {
            kept = s; /* freed by fmi2FreeInstance */
        } else {
            expect(fmi2FreeFMUstate(c, &s), fmi2OK, "fmi2FreeFMUstate", k);
        }
    }
    (void)kept;
    fmi2FreeInstance(c);
    calls++;
}

static void refusals(const struct model *m) {
    fmi2Component c = fmi2Instantiate(m->name, fmi2CoSimulation, "{not-a-guid}", NULL, &callbacks, fmi2False,
                                      fmi2False);
    if (c != NULL) failures++;
    c = fmi2Instantiate(m->name, fmi2ModelExchange, m->guid, NULL, &callbacks, fmi2False, fmi2False);
    if (c != NULL) failures++;
    expect(fmi2DoStep(NULL, 0.0, 1e-3, fmi2False), fmi2Error, "fmi2DoStep(NULL)", 0);
    fmi2FreeInstance(NULL);
    calls += 3;
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s <GUID of MRDamper> <GUID of QuarterCar> <cycles> <states>\n", argv[0]);
        return 2;
    }
    long cycles = atol(argv[3]), states = atol(argv[4]);
    /* Value references from modelDescription/<Model>.toml: inputs v, i and f, v_m,
       x, a; inputs x_r, v_r and x_s, a_s, f, i. */
    struct model models[2] = {
        {"damper", argv[1], {1, 2}, {3, 4, 5, 6}, 113, 0.09},
        {"car", argv[2], {1, 2}, {3, 7, 9, 10}, 220, 0.02},
    };
    for (int i = 0; i < 2; i++) {
        refusals(&models[i]);
        life_cycles(&models[i], cycles);
        state_cycles(&models[i], states);
    }
    if (failures) {
        fprintf(stderr, "memory_check: %d unexpected statuses\n", failures);
        return 1;
    }
    printf("memory_check: ok, %ld life cycles and %ld state cycles per FMU, %ld calls, %ld log messages\n", cycles,
           states, calls, messages);
    return 0;
}
