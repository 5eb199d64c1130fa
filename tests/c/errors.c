/* Error paths of the C ABI from a C host: NULLs, malformed JSON, unknown keys, NaN,
 * out-of-range values, truncated error buffers, status strings. Exits non-zero on the
 * first failed check; prints one line per check. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "capsule_lbm.h"

static int failures = 0;

#define CHECK(cond, ...)                                                                   \
    do {                                                                                   \
        if (cond) {                                                                        \
            printf("ok   %s\n", #cond);                                                    \
        } else {                                                                           \
            printf("FAIL %s: ", #cond);                                                    \
            printf(__VA_ARGS__);                                                           \
            printf("\n");                                                                  \
            failures++;                                                                    \
        }                                                                                  \
    } while (0)

static const char *FLUID =
    "{\"scene\":\"shear\",\"shape\":\"none\",\"domain\":[8,4,16],\"wall_velocity\":0.01,"
    "\"nu\":0.1,\"threads\":1}";

/* init that must fail: returns the status, leaves the message in err. */
static int32_t init_fails(const char *json, char *err, size_t len) {
    CapsuleSim *sim = (CapsuleSim *)&failures; /* must be set to NULL */
    int32_t rc = capsule_init(json, &sim, err, len);
    CHECK(sim == NULL, "*out not NULL after a failed init of %s", json);
    return rc;
}

int main(void) {
    char err[512];
    CapsuleSim *sim = NULL;
    double x = -7.0, xyz[3] = {1.0, 1.0, 1.0}, u[3] = {-7.0, -7.0, -7.0};
    int32_t rc;

    CHECK(capsule_abi_version() == CAPSULE_ABI_VERSION, "abi %u", (unsigned)capsule_abi_version());
    CHECK(strcmp(capsule_status_str(CAPSULE_STATUS_OK), "ok") == 0, "%s", capsule_status_str(0));
    CHECK(strcmp(capsule_status_str(-42), "unknown status") == 0, "%s", capsule_status_str(-42));
    CHECK(CAPSULE_STATUS_NULL_ARGUMENT == -1 && CAPSULE_STATUS_INVALID_ARGUMENT == -2 &&
              CAPSULE_STATUS_UNSTABLE == -3 && CAPSULE_STATUS_WRONG_STATE == -4 &&
              CAPSULE_STATUS_IO == -5 && CAPSULE_STATUS_PANIC == -6 &&
              CAPSULE_STATUS_CANCELLED == -7 && CAPSULE_STATUS_OUT_OF_MEMORY == -8,
          "status numbers changed");

    /* Malformed JSON, unknown key, out-of-range value, wrong type. */
    rc = init_fails("{\"scene\":\"shear\",", err, sizeof err);
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT, "rc %d", rc);
    CHECK(strstr(err, "scene JSON") && strstr(err, "EOF"), "message: %s", err);
    rc = init_fails("{\"radius\":4,\"viscosity\":0.1}", err, sizeof err);
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT, "rc %d", rc);
    CHECK(strstr(err, "unknown field") && strstr(err, "`viscosity`"), "message: %s", err);
    rc = init_fails("{\"nu\":3}", err, sizeof err);
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT && strstr(err, "`nu`"), "rc %d: %s", rc, err);
    rc = init_fails("[1,2,3]", err, sizeof err);
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT && strstr(err, "scene JSON"), "rc %d: %s", rc, err);
    rc = init_fails("{\"scene\":\"sh\xe9" "ar\"}", err, sizeof err);
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT && strstr(err, "UTF-8"), "rc %d: %s", rc, err);

    /* A tiny buffer: truncated and NUL-terminated, nothing written past it. */
    memset(err, 'x', sizeof err);
    rc = init_fails("{\"bogus\":1}", err, 5);
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT && strcmp(err, "caps") == 0 && err[5] == 'x',
          "rc %d: [%.8s]", rc, err);
    CHECK(init_fails("{\"bogus\":1}", NULL, 100) == CAPSULE_STATUS_INVALID_ARGUMENT, "NULL err");

    /* NULL out and NULL instance. */
    rc = capsule_init(FLUID, NULL, err, sizeof err);
    CHECK(rc == CAPSULE_STATUS_NULL_ARGUMENT && strstr(err, "`out` is NULL"), "rc %d: %s", rc, err);
    CHECK(capsule_do_step(NULL, 0.1) == CAPSULE_STATUS_NULL_ARGUMENT, "do_step(NULL)");
    CHECK(capsule_get_dxz(NULL, &x) == CAPSULE_STATUS_NULL_ARGUMENT && x == -7.0, "get_dxz(NULL)");
    CHECK(capsule_last_error(NULL) != NULL && strstr(capsule_last_error(NULL), "NULL"), "last_error");
    capsule_free(NULL);

    /* A good instance, then bad calls on it. */
    rc = capsule_init(FLUID, &sim, err, sizeof err);
    CHECK(rc == CAPSULE_STATUS_OK && sim != NULL, "init: %s", err);
    if (sim == NULL) return 1;
    CHECK(strcmp(capsule_last_error(sim), "") == 0, "fresh message: %s", capsule_last_error(sim));
    CHECK(capsule_get_time(sim, NULL) == CAPSULE_STATUS_NULL_ARGUMENT, "get_time(sim, NULL)");
    CHECK(strcmp(capsule_last_error(sim), "capsule_get_time: `t` is NULL") == 0, "%s",
          capsule_last_error(sim));
    rc = capsule_set_wall_velocity(sim, nan(""));
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT, "rc %d", rc);
    CHECK(strstr(capsule_last_error(sim), "`wall_velocity`") && strstr(capsule_last_error(sim), "NaN"),
          "%s", capsule_last_error(sim));
    rc = capsule_do_step(sim, -1.0);
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT && strstr(capsule_last_error(sim), "`dt`"), "%d %s",
          rc, capsule_last_error(sim));
    {
        /* The full message's length, like strlen: a buffer of len + 1 bytes holds it. */
        size_t len = 0;
        CHECK(capsule_last_error_length(sim, &len) == CAPSULE_STATUS_OK &&
                  len == strlen(capsule_last_error(sim)) && len > 20,
              "len %zu for %s", len, capsule_last_error(sim));
        CHECK(capsule_last_error_length(sim, NULL) == CAPSULE_STATUS_NULL_ARGUMENT, "NULL len");
    }
    CHECK(capsule_cancel(sim) == CAPSULE_STATUS_OK, "a cancel while nothing runs");
    xyz[2] = 99.0;
    rc = capsule_sample_velocity(sim, xyz, u);
    CHECK(rc == CAPSULE_STATUS_INVALID_ARGUMENT && u[0] == -7.0, "rc %d u %g", rc, u[0]);
    CHECK(strstr(capsule_last_error(sim), "xyz[2]"), "%s", capsule_last_error(sim));
    CHECK(capsule_trace_open(sim, "", NULL) == CAPSULE_STATUS_INVALID_ARGUMENT, "empty path");
    CHECK(capsule_trace_open(sim, NULL, NULL) == CAPSULE_STATUS_NULL_ARGUMENT, "NULL path");

    /* Good calls still work, and the time advanced only by the good step. */
    CHECK(capsule_do_step(sim, 0.25) == CAPSULE_STATUS_OK, "%s", capsule_last_error(sim));
    CHECK(capsule_get_time(sim, &x) == CAPSULE_STATUS_OK && x == 0.25, "t = %g", x);
    xyz[2] = 4.0;
    CHECK(capsule_sample_velocity(sim, xyz, u) == CAPSULE_STATUS_OK && u[0] < 0.0 && u[0] > -0.01,
          "u_x(z=4) = %g", u[0]);
    capsule_free(sim);

    printf("%s\n", failures ? "errors: FAILED" : "errors: all checks passed");
    return failures ? 1 : 0;
}
