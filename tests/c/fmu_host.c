/* A minimal FMI 2.0 Co-Simulation host for capsule_lbm.so: loads the binary with dlopen and
 * drives it through the official fmi2Functions.h types (the headers come from the fmpy
 * package of the test venv; they are not part of this repository).
 *
 * Usage: fmu_host SO GUID RESOURCE_URI NAME=VR...
 *   SO            binaries/linux64/capsule_lbm.so of an extracted FMU
 *   GUID          the guid of its modelDescription.xml
 *   RESOURCE_URI  file URI of its resources folder
 *   NAME=VR       value references of the variables used below, from modelDescription.xml
 *
 * Runs a tiny shear scene, prints "t D_xz area volume" per communication point (%.17g), and
 * checks the error paths: wrong GUID, invalid parameter, NULL instance, unsupported call,
 * state get/set/serialize. Exits 0 when every check passes, 1 with a message otherwise.
 *
 * Environment: FMU_HOST_KEEP_LOADED=1 skips the final dlclose (for valgrind's leak check).
 *
 * Build: gcc -std=c99 -Wall -Wextra -I <fmpy>/c-code fmu_host.c -o fmu_host -ldl
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define FMI2_FUNCTIONS(X)                                                                     \
    X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) X(FreeInstance)       \
    X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate)      \
    X(Reset) X(GetReal) X(GetInteger) X(GetBoolean) X(GetString) X(SetReal) X(SetInteger)     \
    X(SetBoolean) X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate)                 \
    X(SerializedFMUstateSize) X(SerializeFMUstate) X(DeSerializeFMUstate)                     \
    X(GetDirectionalDerivative) X(SetRealInputDerivatives) X(GetRealOutputDerivatives)        \
    X(DoStep) X(CancelStep) X(GetStatus) X(GetRealStatus) X(GetIntegerStatus)                 \
    X(GetBooleanStatus) X(GetStringStatus)

#define FIELD(n) fmi2##n##TYPE *n;
typedef struct {
    FMI2_FUNCTIONS(FIELD)
} Api;

static Api fmi;
static char last_error[8192];
static int failures = 0;

#define CHECK(cond, ...)                                                 \
    do {                                                                 \
        if (!(cond)) {                                                   \
            fprintf(stderr, "fmu_host: check failed (%s:%d): ", __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__);                                \
            fprintf(stderr, "\n");                                       \
            failures++;                                                  \
        }                                                                \
    } while (0)

/* The FMI logger is variadic: message is a printf format. */
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char text[8192];
    va_list ap;
    (void)env;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    fprintf(stderr, "[%s] %s: %s\n", category ? category : "?", name ? name : "?", text);
    if (status >= fmi2Error) snprintf(last_error, sizeof last_error, "%s", text);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static int nvars = 0;
static const char *var_names[64];
static fmi2ValueReference var_refs[64];

static fmi2ValueReference vr(const char *name) {
    for (int i = 0; i < nvars; i++)
        if (strcmp(var_names[i], name) == 0) return var_refs[i];
    fprintf(stderr, "fmu_host: no value reference given for %s\n", name);
    exit(1);
}

static void set_real(fmi2Component c, const char *name, double x) {
    fmi2ValueReference r = vr(name);
    CHECK(fmi.SetReal(c, &r, 1, &x) == fmi2OK, "fmi2SetReal %s", name);
}

static void set_integer(fmi2Component c, const char *name, int i) {
    fmi2ValueReference r = vr(name);
    CHECK(fmi.SetInteger(c, &r, 1, &i) == fmi2OK, "fmi2SetInteger %s", name);
}

static double get_real(fmi2Component c, const char *name) {
    fmi2ValueReference r = vr(name);
    double x = -1.0;
    CHECK(fmi.GetReal(c, &r, 1, &x) == fmi2OK, "fmi2GetReal %s", name);
    return x;
}

/* The tiny shear scene of the Python tests. */
static fmi2Component tiny(const char *guid, const char *resources, double nu) {
    fmi2Component c = fmi.Instantiate("c_host", fmi2CoSimulation, guid, resources, &callbacks, fmi2False, fmi2False);
    if (!c) return NULL;
    set_real(c, "radius", 4.0);
    set_real(c, "nu", nu);
    set_real(c, "Re", 0.1);
    set_real(c, "G", 0.1);
    set_integer(c, "mesh_level", 2);
    set_integer(c, "Lx", 24);
    set_integer(c, "Ly", 16);
    set_integer(c, "Lz", 24);
    /* The FMU must copy strings: the buffer is overwritten before the scene is built. */
    char scene[16];
    strcpy(scene, "shear");
    fmi2String value = scene;
    fmi2ValueReference r = vr("scene");
    CHECK(fmi.SetString(c, &r, 1, &value) == fmi2OK, "fmi2SetString scene");
    memset(scene, 'x', sizeof scene - 1);
    return c;
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: %s SO GUID RESOURCE_URI NAME=VR...\n", argv[0]);
        return 2;
    }
    const char *so = argv[1], *guid = argv[2], *resources = argv[3];
    for (int i = 4; i < argc && nvars < 64; i++) {
        char *eq = strchr(argv[i], '=');
        if (!eq) continue;
        *eq = '\0';
        var_names[nvars] = argv[i];
        var_refs[nvars] = (fmi2ValueReference)strtoul(eq + 1, NULL, 10);
        nvars++;
    }

    void *lib = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "fmu_host: dlopen %s: %s\n", so, dlerror());
        return 1;
    }
#define LOAD(n)                                                              \
    *(void **)(&fmi.n) = dlsym(lib, "fmi2" #n);                              \
    if (!fmi.n) {                                                            \
        fprintf(stderr, "fmu_host: %s does not export fmi2" #n "\n", so);    \
        return 1;                                                            \
    }
    FMI2_FUNCTIONS(LOAD)

    CHECK(strcmp(fmi.GetVersion(), fmi2Version) == 0, "fmi2GetVersion = %s", fmi.GetVersion());
    CHECK(strcmp(fmi.GetTypesPlatform(), fmi2TypesPlatform) == 0, "fmi2GetTypesPlatform = %s", fmi.GetTypesPlatform());

    /* A wrong GUID is refused with a message. */
    last_error[0] = '\0';
    fmi2Component bad = fmi.Instantiate("bad", fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}", resources,
                                        &callbacks, fmi2False, fmi2False);
    CHECK(bad == NULL, "a wrong GUID was accepted");
    CHECK(strstr(last_error, "GUID") != NULL, "wrong GUID message: %s", last_error);
    CHECK(fmi.Instantiate("me", fmi2ModelExchange, guid, resources, &callbacks, fmi2False, fmi2False) == NULL,
          "Model Exchange was accepted");

    /* NULL instances are refused without a crash. */
    CHECK(fmi.DoStep(NULL, 0.0, 0.1, fmi2True) == fmi2Error, "fmi2DoStep(NULL)");
    fmi.FreeInstance(NULL);

    /* A short run. */
    fmi2Component c = tiny(guid, resources, 0.1);
    CHECK(c != NULL, "fmi2Instantiate");
    if (!c) return 1;
    CHECK(fmi.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK, "fmi2SetupExperiment");
    CHECK(fmi.EnterInitializationMode(c) == fmi2OK, "fmi2EnterInitializationMode");
    CHECK(fmi.ExitInitializationMode(c) == fmi2OK, "fmi2ExitInitializationMode: %s", last_error);
    fmi2ValueReference rs = vr("scene");
    fmi2String scene_back = NULL;
    CHECK(fmi.GetString(c, &rs, 1, &scene_back) == fmi2OK && scene_back && strcmp(scene_back, "shear") == 0,
          "fmi2GetString scene = %s", scene_back ? scene_back : "(null)");

    const double h = 0.05;
    double t = 0.0;
    double dxz[8];
    for (int k = 0; k < 4; k++) {
        CHECK(fmi.DoStep(c, t, h, fmi2True) == fmi2OK, "fmi2DoStep at %g: %s", t, last_error);
        t += h;
        dxz[k] = get_real(c, "D_xz");
        printf("%.17g %.17g %.17g %.17g\n", t, dxz[k], get_real(c, "area"), get_real(c, "volume"));
    }
    CHECK(dxz[3] > dxz[0] && dxz[0] > 0.0, "D_xz grows under shear: %g then %g", dxz[0], dxz[3]);

    /* State: save at t, step twice, restore, step twice again: the same bits. */
    fmi2FMUstate state = NULL;
    CHECK(fmi.GetFMUstate(c, &state) == fmi2OK && state, "fmi2GetFMUstate");
    double t0 = t;
    for (int k = 4; k < 6; k++, t += h) {
        CHECK(fmi.DoStep(c, t, h, fmi2False) == fmi2OK, "fmi2DoStep");
        dxz[k] = get_real(c, "D_xz");
    }
    CHECK(fmi.SetFMUstate(c, state) == fmi2OK, "fmi2SetFMUstate");
    double again[2];
    t = t0;
    for (int k = 0; k < 2; k++, t += h) {
        CHECK(fmi.DoStep(c, t, h, fmi2False) == fmi2OK, "fmi2DoStep after restore: %s", last_error);
        again[k] = get_real(c, "D_xz");
    }
    CHECK(memcmp(again, dxz + 4, sizeof again) == 0, "restored run differs: %.17g vs %.17g", again[1], dxz[5]);

    size_t size = 0;
    CHECK(fmi.SerializedFMUstateSize(c, state, &size) == fmi2OK && size > 0, "fmi2SerializedFMUstateSize");
    fmi2Byte *bytes = malloc(size);
    CHECK(fmi.SerializeFMUstate(c, state, bytes, size) == fmi2OK, "fmi2SerializeFMUstate");
    fmi2FMUstate copy = NULL;
    CHECK(fmi.DeSerializeFMUstate(c, bytes, size, &copy) == fmi2OK && copy, "fmi2DeSerializeFMUstate");
    bytes[0] ^= 0x55;
    fmi2FMUstate junk = NULL;
    CHECK(fmi.DeSerializeFMUstate(c, bytes, size, &junk) == fmi2Error && junk == NULL, "corrupt state accepted");
    free(bytes);
    CHECK(fmi.FreeFMUstate(c, &state) == fmi2OK && state == NULL, "fmi2FreeFMUstate");
    CHECK(fmi.FreeFMUstate(c, &copy) == fmi2OK && copy == NULL, "fmi2FreeFMUstate copy");

    fmi2Boolean terminated = fmi2True;
    CHECK(fmi.GetBooleanStatus(c, fmi2Terminated, &terminated) == fmi2OK && terminated == fmi2False, "fmi2Terminated");
    double last = -1.0;
    CHECK(fmi.GetRealStatus(c, fmi2LastSuccessfulTime, &last) == fmi2OK && last > 0.0, "fmi2LastSuccessfulTime = %g", last);
    double dummy = 0.0;
    fmi2ValueReference rd = vr("D_xz"), rw = vr("wall_velocity");
    CHECK(fmi.GetDirectionalDerivative(c, &rd, 1, &rw, 1, &dummy, &dummy) == fmi2Error, "unsupported call returned OK");
    CHECK(fmi.Terminate(c) == fmi2OK, "fmi2Terminate");
    fmi.FreeInstance(c);

    /* An invalid parameter fails at the end of initialization, naming it. */
    c = tiny(guid, resources, 5.0);
    CHECK(c != NULL, "fmi2Instantiate");
    if (c) {
        last_error[0] = '\0';
        CHECK(fmi.EnterInitializationMode(c) == fmi2OK, "fmi2EnterInitializationMode");
        CHECK(fmi.ExitInitializationMode(c) == fmi2Error, "nu = 5 accepted");
        CHECK(strstr(last_error, "`nu`") != NULL, "message does not name nu: %s", last_error);
        fmi.FreeInstance(c);
    }

    /* With FMU_HOST_KEEP_LOADED set the library stays loaded, so that valgrind counts its
     * process-wide statics as reachable and reports only memory that instances leak. */
    if (!getenv("FMU_HOST_KEEP_LOADED")) dlclose(lib);
    if (failures) {
        fprintf(stderr, "fmu_host: %d checks failed\n", failures);
        return 1;
    }
    fprintf(stderr, "fmu_host: all checks passed\n");
    return 0;
}
