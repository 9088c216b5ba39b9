/* Every kernel of tilthex_arm2 and 100 controller steps through the C interface, for
 * capi/tests/c_program.rs, which compiles this file against `skyarm header`'s output and
 * libskyarm_capi.a and compares what it prints with the Rust side.
 *
 * Input (argv[1], whitespace-separated numbers): S, then S states (q, qd: 2 NQ values);
 * T, then T controller steps (q, qd, then the 24 values of skyarm_desired).
 * Output: per state one line per kernel, "<name> v...", and per step "step <status> v..."
 * (rotors then tau); numbers as %.17g so that they read back exactly. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "skyarm.h"

#define NQ SKYARM_TILTHEX_ARM2_NQ
#define NU SKYARM_TILTHEX_ARM2_NU

static void print(const char *name, const double *v, int n) {
    printf("%s", name);
    for (int i = 0; i < n; i++) printf(" %.17g", v[i]);
    printf("\n");
}

static int read_values(FILE *f, double *v, int n) {
    for (int i = 0; i < n; i++)
        if (fscanf(f, "%lf", &v[i]) != 1) return 0;
    return 1;
}

int main(int argc, char **argv) {
    if (argc != 2) { fprintf(stderr, "usage: check INPUT\n"); return 2; }
    FILE *f = fopen(argv[1], "r");
    if (!f) { perror(argv[1]); return 2; }
    int states = 0, steps = 0;
    if (fscanf(f, "%d", &states) != 1) return 2;
    for (int s = 0; s < states; s++) {
        double q[NQ], qd[NQ], out[SKYARM_TILTHEX_ARM2_EVALUATE_LEN];
        if (!read_values(f, q, NQ) || !read_values(f, qd, NQ)) return 2;
        skyarm_tilthex_arm2_evaluate(q, qd, out);
        print("evaluate", out, SKYARM_TILTHEX_ARM2_EVALUATE_LEN);
        skyarm_tilthex_arm2_mass_matrix(q, out);
        print("mass_matrix", out, NQ * NQ);
        skyarm_tilthex_arm2_coriolis(q, qd, out);
        print("coriolis", out, NQ);
        skyarm_tilthex_arm2_gravity(q, out);
        print("gravity", out, NQ);
        skyarm_tilthex_arm2_nonlinear_effects(q, qd, out);
        print("nonlinear_effects", out, NQ);
        skyarm_tilthex_arm2_jacobian(q, out);
        print("jacobian", out, 6 * NQ);
        skyarm_tilthex_arm2_jacobian_dot(q, qd, out);
        print("jacobian_dot", out, 6 * NQ);
        skyarm_tilthex_arm2_allocation(q + 3, out);
        print("allocation", out, 6 * NU);
        skyarm_tilthex_arm2_end_effector(q, out);
        print("end_effector", out, 12);
    }
    void *controller = aligned_alloc(skyarm_tilthex_arm2_controller_align(),
                                     ((skyarm_tilthex_arm2_controller_size() + skyarm_tilthex_arm2_controller_align() - 1) /
                                      skyarm_tilthex_arm2_controller_align()) * skyarm_tilthex_arm2_controller_align());
    if (!controller || skyarm_tilthex_arm2_controller_init(controller) != SKYARM_OK) return 3;
    if (skyarm_tilthex_arm2_controller_init(NULL) != SKYARM_BAD_ARGUMENT) return 4;
    if (skyarm_tilthex_arm2_controller_set_landed(NULL, 1) != SKYARM_BAD_ARGUMENT) return 4;
    if (fscanf(f, "%d", &steps) != 1) return 2;
    for (int s = 0; s < steps; s++) {
        double q[NQ], qd[NQ], rotors[NU], tau[NQ], outputs[NU + NQ];
        skyarm_desired desired;
        skyarm_report report;
        if (!read_values(f, q, NQ) || !read_values(f, qd, NQ) || !read_values(f, (double *)&desired, 24)) return 2;
        memset(rotors, 0, sizeof rotors);
        memset(tau, 0, sizeof tau);
        /* Landed for the first 20 steps, as the Rust side (c_program.rs). */
        if (skyarm_tilthex_arm2_controller_set_landed(controller, s < 20) != SKYARM_OK) return 5;
        int status = skyarm_tilthex_arm2_controller_step(controller, q, qd, &desired, rotors, tau, &report);
        memcpy(outputs, rotors, sizeof rotors);
        memcpy(outputs + NU, tau, sizeof tau);
        char name[32];
        snprintf(name, sizeof name, "step %d", status);
        print(name, outputs, NU + NQ);
    }
    free(controller);
    fclose(f);

    /* The navigation filter on a hover that rocks: IMU samples at 1 kHz, a fix every 10 ms
     * taken 3 samples before it arrives (the Rust side feeds its own filter the same). */
    skyarm_navigation_settings settings;
    if (skyarm_navigation_default_settings(&settings) != SKYARM_OK) return 5;
    size_t align = skyarm_navigation_align();
    void *filter = aligned_alloc(align, (skyarm_navigation_size() + align - 1) / align * align);
    if (!filter || skyarm_navigation_init(filter, &settings) != SKYARM_OK) return 6;
    for (int k = 0; k <= 300; k++) {
        if (k % 10 == 3) {
            int taken = k - 3;
            double position[3] = {0.001 * (taken % 5 - 2), -0.0005 * (taken % 3 - 1), 1.5};
            double quaternion[4] = {1.0, 0.0, 0.0, 0.0};
            int status = skyarm_navigation_fix(filter, (uint64_t)taken * 1000, position, quaternion);
            double state[12];
            if (skyarm_navigation_base_state(filter, state, state + 6) != SKYARM_OK) return 7;
            char name[32];
            snprintf(name, sizeof name, "navigation %d", status);
            print(name, state, 12);
        }
        double gyro[3] = {0.002 * (k % 7 - 3), -0.001 * (k % 5 - 2), 0.0005 * (k % 3 - 1)};
        double accel[3] = {0.01 * (k % 4 - 1.5), -0.02 * (k % 3 - 1), 9.81 + 0.01 * (k % 6 - 2.5)};
        if (skyarm_navigation_imu(filter, (uint64_t)(k + 1) * 1000, gyro, accel) != SKYARM_OK) return 8;
    }
    free(filter);
    return 0;
}
