/* A master that never frees its FMU states: 100 times, instantiate the FMU, initialize it,
 * take 10 FMU states and free only the instance. Run under valgrind by tests/valgrind.rs; the
 * instance owns its states, so nothing may be lost.
 *
 * usage: states_left_live LIBRARY.so GUID
 * exit status: 0 when every call returned fmi2OK, 1 otherwise (the failing call on stderr).
 */
#include <dlfcn.h>
#include <stddef.h>
#include <stdio.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef int fmi2Status; /* 0 = fmi2OK */

typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void quiet(void *env, const char *name, fmi2Status s, const char *cat, const char *msg, ...) {
    (void)env; (void)name; (void)s; (void)cat; (void)msg;
}

typedef fmi2Component (*instantiate_t)(const char *, int, const char *, const char *,
                                       const fmi2CallbackFunctions *, int, int);
typedef void (*free_instance_t)(fmi2Component);
typedef fmi2Status (*setup_t)(fmi2Component, int, double, double, int, double);
typedef fmi2Status (*mode_t)(fmi2Component);
typedef fmi2Status (*get_state_t)(fmi2Component, fmi2FMUstate *);

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) fprintf(stderr, "missing symbol %s\n", name);
    return p;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s LIBRARY.so GUID\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    instantiate_t instantiate = (instantiate_t)sym(lib, "fmi2Instantiate");
    free_instance_t free_instance = (free_instance_t)sym(lib, "fmi2FreeInstance");
    setup_t setup = (setup_t)sym(lib, "fmi2SetupExperiment");
    mode_t enter = (mode_t)sym(lib, "fmi2EnterInitializationMode");
    mode_t leave = (mode_t)sym(lib, "fmi2ExitInitializationMode");
    get_state_t get_state = (get_state_t)sym(lib, "fmi2GetFMUstate");
    if (!instantiate || !free_instance || !setup || !enter || !leave || !get_state) return 2;
    fmi2CallbackFunctions cb = {quiet, NULL, NULL, NULL, NULL};
    for (int round = 0; round < 100; round++) {
        fmi2Component c = instantiate("leak", 1 /* fmi2CoSimulation */, argv[2], NULL, &cb, 0, 0);
        if (!c) {
            fprintf(stderr, "round %d: fmi2Instantiate returned NULL\n", round);
            return 1;
        }
        if (setup(c, 0, 0.0, 0.0, 1, 1.0) || enter(c) || leave(c)) {
            fprintf(stderr, "round %d: initialization failed\n", round);
            return 1;
        }
        for (int k = 0; k < 10; k++) {
            fmi2FMUstate s = NULL;
            if (get_state(c, &s) || !s) {
                fprintf(stderr, "round %d: fmi2GetFMUstate %d failed\n", round, k);
                return 1;
            }
        }
        free_instance(c);
    }
    /* no dlclose: what the library's statics hold (its GUID cache) stays reachable, and what
     * is lost is what the instances lost */
    return 0;
}
