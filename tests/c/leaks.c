/* Repeated init/step/free, with failures in between, for valgrind: no leak and no invalid
 * access may show (run by tests/c/run.sh under valgrind --error-exitcode=1). Kept tiny:
 * valgrind runs it about 50 times slower than native. */
#include <stdio.h>

#include "capsule_lbm.h"

static const char *SCENES[2] = {
    "{\"scene\":\"shear\",\"shape\":\"none\",\"domain\":[8,4,8],\"wall_velocity\":0.01,"
    "\"nu\":0.1,\"threads\":2}",
    "{\"scene\":\"shear\",\"radius\":2,\"domain\":[12,8,12],\"G\":0.1,\"Re\":0.01,\"nu\":0.1,"
    "\"mesh_level\":1,\"threads\":2}",
};

int main(void) {
    int round;
    for (round = 0; round < 4; round++) {
        char err[64];
        CapsuleSim *sim = NULL;
        double d = 0.0, xyz[3] = {2.0, 2.0, 3.0}, u[3];
        if (capsule_init(SCENES[round % 2], &sim, err, sizeof err) != CAPSULE_STATUS_OK) {
            fprintf(stderr, "init: %s\n", err);
            return 1;
        }
        if (capsule_run_steps(sim, 20) != CAPSULE_STATUS_OK ||
            capsule_get_dxz(sim, &d) != CAPSULE_STATUS_OK ||
            capsule_sample_velocity(sim, xyz, u) != CAPSULE_STATUS_OK) {
            fprintf(stderr, "step: %s\n", capsule_last_error(sim));
            capsule_free(sim);
            return 1;
        }
        /* Failing calls allocate and replace the stored message. */
        if (capsule_do_step(sim, -1.0) != CAPSULE_STATUS_INVALID_ARGUMENT ||
            capsule_get_time(sim, NULL) != CAPSULE_STATUS_NULL_ARGUMENT) {
            fprintf(stderr, "expected failures did not fail\n");
            capsule_free(sim);
            return 1;
        }
        capsule_free(sim);
        /* A failed init must not leak either (the message is truncated into err). */
        if (capsule_init("{\"scene\":\"shear\",\"bogus\":1}", &sim, err, sizeof err) == 0 || sim) {
            fprintf(stderr, "bogus scene accepted\n");
            return 1;
        }
        printf("round %d: D_xz = %.3e\n", round, d);
    }
    return 0;
}
