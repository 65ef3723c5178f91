/* The native C API (include/accpot.h): forced heave of a circle, a state round trip and the
 * error conventions. Prints "time,force.heave.total" per step.
 *
 *   gcc -std=c11 -Wall -Wextra -Werror -Iinclude examples/c/accpot_demo.c \
 *       -Ltarget/release -laccpot -Wl,-rpath,$PWD/target/release -o accpot_demo
 *
 * Usage: accpot_demo STEPS STEP [NAME=VALUE ...]   (real parameters set before accpot_init)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accpot.h"

#define CHECK(sim, call)                                                         \
    do {                                                                         \
        AccpotStatus s_ = (call);                                                \
        if (s_ != ACCPOT_OK) {                                                   \
            fprintf(stderr, "%s: status %d: %s\n", #call, (int)s_,               \
                    accpot_last_error(sim));                                     \
            return 1;                                                            \
        }                                                                        \
    } while (0)

#define EXPECT(cond)                                                             \
    do {                                                                         \
        if (!(cond)) {                                                           \
            fprintf(stderr, "expectation failed: %s\n", #cond);                  \
            return 1;                                                            \
        }                                                                        \
    } while (0)

int main(int argc, char **argv) {
    int steps = argc > 1 ? atoi(argv[1]) : 4;
    double h = argc > 2 ? atof(argv[2]) : 0.05;

    /* Errors: a status, a message, and the handle stays usable. */
    accpot_free(NULL);
    EXPECT(accpot_init(NULL) == ACCPOT_INVALID_ARGUMENT);
    EXPECT(accpot_warning_count(NULL) == 0 && accpot_last_warning(NULL)[0] == '\0');
    AccpotSim *bad = accpot_new();
    EXPECT(accpot_set_parameter(bad, "section.radius", -1.0) == ACCPOT_OK);
    EXPECT(accpot_init(bad) == ACCPOT_INVALID_PARAMETER);
    EXPECT(strstr(accpot_last_error(bad), "section.radius") != NULL);
    EXPECT(accpot_set_parameter(bad, "no.such.parameter", 1.0) == ACCPOT_INVALID_ARGUMENT);
    EXPECT(accpot_do_step(bad, h) == ACCPOT_CALL_ORDER);
    EXPECT(accpot_set_parameter_string(bad, "motion.heave.mode", "sideways") == ACCPOT_INVALID_ARGUMENT);
    accpot_free(bad);

    AccpotSim *sim = accpot_new();
    EXPECT(sim != NULL);
    CHECK(sim, accpot_set_parameter(sim, "motion.heave.amplitude", 0.1));
    CHECK(sim, accpot_set_parameter_string(sim, "solver.formulation", "bandyk"));
    for (int i = 3; i < argc; i++) {
        char name[128];
        const char *eq = strchr(argv[i], '=');
        if (!eq || (size_t)(eq - argv[i]) >= sizeof name) {
            fprintf(stderr, "expected NAME=VALUE, got `%s`\n", argv[i]);
            return 2;
        }
        memcpy(name, argv[i], (size_t)(eq - argv[i]));
        name[eq - argv[i]] = '\0';
        CHECK(sim, accpot_set_parameter(sim, name, atof(eq + 1)));
    }
    CHECK(sim, accpot_init(sim));

    AccpotOutputs out;
    CHECK(sim, accpot_get_outputs(sim, &out));
    printf("%.17g,%.17g\n", out.time, out.force_total[1]);
    unsigned char *blob = NULL;
    size_t size = 0;
    size_t warnings_seen = 0;
    for (int k = 0; k < steps; k++) {
        CHECK(sim, accpot_do_step(sim, h));
        /* A step that leaves warnings still returns ACCPOT_OK: report the new ones. */
        if (accpot_warning_count(sim) > warnings_seen) {
            fprintf(stderr, "warning: %s\n", accpot_last_warning(sim));
            warnings_seen = accpot_warning_count(sim);
        }
        CHECK(sim, accpot_get_outputs(sim, &out));
        printf("%.17g,%.17g\n", out.time, out.force_total[1]);
        /* The struct layout agrees with the by-name getter. */
        double by_name = 0.0;
        CHECK(sim, accpot_get_output(sim, "impulsive_added_mass.roll_heave", &by_name));
        EXPECT(by_name == out.impulsive_added_mass[2][1]);
        CHECK(sim, accpot_get_output(sim, "wave.4.elevation", &by_name));
        EXPECT(by_name == out.probe_elevation[ACCPOT_PROBES - 1]);
        if (k + 1 == steps / 2) {
            EXPECT(accpot_save_state(sim, NULL, 0, &size) == ACCPOT_BUFFER_TOO_SMALL);
            blob = malloc(size);
            CHECK(sim, accpot_save_state(sim, blob, size, &size));
        }
    }
    double last = out.force_total[1];
    if (blob) {
        blob[0] ^= 0xff;
        EXPECT(accpot_restore_state(sim, blob, size) == ACCPOT_STATE);
        blob[0] ^= 0xff;
        CHECK(sim, accpot_restore_state(sim, blob, size));
        free(blob);
        for (int k = steps / 2; k < steps; k++) {
            CHECK(sim, accpot_do_step(sim, h));
        }
        CHECK(sim, accpot_get_outputs(sim, &out));
        EXPECT(out.force_total[1] == last);
        printf("restored,%.17g\n", out.force_total[1]);
    }
    printf("version,%s\n", accpot_version());
    accpot_free(sim);
    return 0;
}
