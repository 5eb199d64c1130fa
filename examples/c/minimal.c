/* Minimal C host of capsule-lbm: a capsule in shear flow, stepped in scene time.
 *
 * Build (after `cargo build --release`):
 *   gcc -std=c99 -Iinclude examples/c/minimal.c -Ltarget/release -lcapsule_lbm \
 *       -Wl,-rpath,$PWD/target/release -o minimal
 * Usage: minimal [SCENE_JSON [T_END [DT]]]   (prints CSV: time,D_xz,inclination,area,volume)
 */
#include <stdio.h>
#include <stdlib.h>

#include "capsule_lbm.h"

static const char *SCENE =
    "{\"scene\":\"shear\",\"radius\":4,\"domain\":[24,16,24],\"G\":0.1,\"Re\":0.1,"
    "\"nu\":0.1,\"mesh_level\":2,\"threads\":2}";

int main(int argc, char **argv) {
    const char *scene = argc > 1 ? argv[1] : SCENE;
    double t_end = argc > 2 ? atof(argv[2]) : 0.5;
    double dt = argc > 3 ? atof(argv[3]) : 0.1;
    char err[512];
    CapsuleSim *sim = NULL;
    int k, n = (int)(t_end / dt + 0.5);

    if (capsule_abi_version() >> 16 != CAPSULE_ABI_VERSION >> 16) {
        fprintf(stderr, "library ABI %u does not match header ABI %u\n",
                (unsigned)capsule_abi_version(), (unsigned)CAPSULE_ABI_VERSION);
        return 1;
    }
    if (capsule_init(scene, &sim, err, sizeof err) != CAPSULE_STATUS_OK) {
        fprintf(stderr, "capsule_init failed: %s\n", err);
        return 1;
    }
    printf("time,D_xz,inclination,area,volume\n");
    for (k = 1; k <= n; k++) {
        double t, d, theta, a, v;
        int32_t rc = capsule_do_step(sim, dt);
        if (rc == CAPSULE_STATUS_OK) rc = capsule_get_time(sim, &t);
        if (rc == CAPSULE_STATUS_OK) rc = capsule_get_dxz(sim, &d);
        if (rc == CAPSULE_STATUS_OK) rc = capsule_get_inclination(sim, &theta);
        if (rc == CAPSULE_STATUS_OK) rc = capsule_get_area(sim, &a);
        if (rc == CAPSULE_STATUS_OK) rc = capsule_get_volume(sim, &v);
        if (rc != CAPSULE_STATUS_OK) {
            fprintf(stderr, "step %d failed (%s): %s\n", k, capsule_status_str(rc),
                    capsule_last_error(sim));
            capsule_free(sim);
            return 1;
        }
        printf("%.17g,%.17g,%.17g,%.17g,%.17g\n", t, d, theta, a, v);
    }
    capsule_free(sim);
    return 0;
}
