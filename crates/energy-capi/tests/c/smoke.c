/* The C ABI from C: compiled and run by tests/c_abi.rs, which checks what it prints
 * against the Rust crates. Prints one "key value..." line per result; exits non-zero if a
 * call does not behave as documented. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "metab_energy.h"

static int failures = 0;

#define CHECK(cond)                                                     \
    do {                                                                \
        if (!(cond)) {                                                  \
            fprintf(stderr, "smoke.c:%d: check failed: %s\n", __LINE__, #cond); \
            failures++;                                                 \
        }                                                               \
    } while (0)

static void print_rates(const char *key, const MetabRates *r) {
    printf("%s %.17g %.17g %.17g %.17g %.17g\n", key, r->activation_heat, r->maintenance_heat,
           r->sl_heat, r->work_rate, r->total);
}

#define LAYOUT(type, field) printf("offset %s.%s %zu\n", #type, #field, offsetof(type, field))

int main(void) {
    /* Layout as this compiler sees the header. */
    printf("size MetabOptions %zu\n", sizeof(MetabOptions));
    printf("size MetabMuscle %zu\n", sizeof(MetabMuscle));
    printf("size MetabMuscleState %zu\n", sizeof(MetabMuscleState));
    printf("size MetabRates %zu\n", sizeof(MetabRates));
    LAYOUT(MetabOptions, model);
    LAYOUT(MetabOptions, heat_floor);
    LAYOUT(MetabOptions, slow_twitch_cap);
    LAYOUT(MetabOptions, aerobic_factor);
    LAYOUT(MetabOptions, heat_floor_w_per_kg);
    LAYOUT(MetabOptions, vmax_ft);
    LAYOUT(MetabOptions, ft_st_vmax_ratio);
    LAYOUT(MetabOptions, smooth_b);
    LAYOUT(MetabOptions, smooth_epsilon);
    LAYOUT(MetabMuscle, ft_percent);
    LAYOUT(MetabMuscle, mass_kg);
    LAYOUT(MetabMuscle, fmax_n);
    LAYOUT(MetabMuscleState, stim);
    LAYOUT(MetabMuscleState, act);
    LAYOUT(MetabMuscleState, lce_m);
    LAYOUT(MetabMuscleState, lce_opt_m);
    LAYOUT(MetabMuscleState, vce_m_per_s);
    LAYOUT(MetabMuscleState, fce_n);
    LAYOUT(MetabMuscleState, fiso);
    LAYOUT(MetabMuscleState, fpe_n);
    LAYOUT(MetabRates, activation_heat);
    LAYOUT(MetabRates, maintenance_heat);
    LAYOUT(MetabRates, sl_heat);
    LAYOUT(MetabRates, work_rate);
    LAYOUT(MetabRates, total);
    printf("version %s\n", metab_energy_version());

    /* One muscle from plain numbers: soleus (20 % FT) fully active, shortening at
     * 12 LCEOPT/s, anaerobic. UMB03: heat 161.2 W/kg. */
    MetabOptions opts;
    CHECK(metab_options_default(&opts) == METAB_OK);
    CHECK(opts.model == METAB_MODEL_UMB03 && opts.aerobic_factor == 1.5);
    opts.aerobic_factor = 1.0;
    MetabRates r;
    CHECK(metab_energy_rates(&opts, 20, 0.2, 0, 1, 1, 0.055, 0.055, -0.66, 0, 1, &r) == METAB_OK);
    CHECK(fabs(r.activation_heat + r.maintenance_heat + r.sl_heat - 161.2) < 1e-9);
    CHECK(r.total == r.activation_heat + r.maintenance_heat + r.sl_heat + r.work_rate);
    CHECK(strlen(metab_last_error()) == 0);
    print_rates("single_umb03", &r);

    /* Defaults through NULL options: S = 1.5. */
    CHECK(metab_energy_rates(NULL, 20, 0.2, 0, 1, 1, 0.055, 0.055, -0.66, 0, 1, &r) == METAB_OK);
    print_rates("single_default", &r);

    /* A compiled model of three muscles, UMB10, smooth, one step of states. */
    MetabMuscle muscles[3] = {{20, 0.3, 0}, {50, 0.5, 0}, {65, 0.2, 0}};
    MetabMuscleState states[3] = {
        {0.9, 0.6, 0.085, 0.08, -0.3, 800, 0.97, 0},
        {0.2, 0.5, 0.07, 0.08, 0.25, 1200, 1.0, 0},
        {0.0, 0.01, 0.08, 0.08, 0.0, 0, 1.0, 0},
    };
    MetabOptions umb10;
    metab_options_default(&umb10);
    umb10.model = METAB_MODEL_UMB10;
    umb10.smooth_b = 100;
    MetabModel *model = metab_model_new(&umb10, muscles, 3);
    CHECK(model != NULL);
    CHECK(metab_model_len(model) == 3);
    MetabRates out[3];
    CHECK(metab_model_rates(model, states, 3, out) == METAB_OK);
    print_rates("batch_umb10_smooth_0", &out[0]);
    print_rates("batch_umb10_smooth_1", &out[1]);
    print_rates("batch_umb10_smooth_2", &out[2]);

    /* The one-call batch gives the same numbers. */
    MetabRates again[3];
    CHECK(metab_energy_rates_batch(&umb10, muscles, states, 3, again) == METAB_OK);
    CHECK(memcmp(out, again, sizeof out) == 0);

    /* Bad input: NaN in muscle 1's STIM, a length mismatch, NULL pointers, a bad model
     * code, a missing FMAX. */
    states[1].stim = NAN;
    CHECK(metab_model_rates(model, states, 3, out) == METAB_ERROR_INVALID_ARGUMENT);
    printf("error_nan %s\n", metab_last_error());
    CHECK(strstr(metab_last_error(), "muscle 1") && strstr(metab_last_error(), "stim"));
    CHECK(metab_model_rates(model, states, 2, out) == METAB_ERROR_LENGTH_MISMATCH);
    printf("error_length %s\n", metab_last_error());
    CHECK(metab_model_rates(model, NULL, 3, out) == METAB_ERROR_NULL_POINTER);
    CHECK(metab_model_rates(NULL, states, 3, out) == METAB_ERROR_NULL_POINTER);
    CHECK(metab_energy_rates(NULL, 20, 0.2, 0, 1, 1, 0.055, 0.055, -0.66, 0, 1, NULL) ==
          METAB_ERROR_NULL_POINTER);
    metab_model_free(model);
    metab_model_free(NULL);

    MetabOptions bad;
    metab_options_default(&bad);
    bad.model = 9;
    CHECK(metab_model_new(&bad, muscles, 3) == NULL);
    printf("error_model %s\n", metab_last_error());
    bad.model = METAB_MODEL_BHARGAVA04_FORCE_DEPENDENT;
    CHECK(metab_model_new(&bad, muscles, 3) == NULL);
    printf("error_fmax %s\n", metab_last_error());
    CHECK(metab_energy_rates(NULL, 120, 0.2, 0, 1, 1, 0.055, 0.055, -0.66, 0, 1, &r) ==
          METAB_ERROR_INVALID_ARGUMENT);
    printf("error_ft %s\n", metab_last_error());

    /* BHARGAVA04 force-dependent with FMAX. */
    MetabOptions fd;
    metab_options_default(&fd);
    fd.model = METAB_MODEL_BHARGAVA04_FORCE_DEPENDENT;
    CHECK(metab_energy_rates(&fd, 35, 0.5, 2000, 0.9, 0.6, 0.088, 0.08, -0.3, 700, 0.8, &r) ==
          METAB_OK);
    print_rates("single_bhargava04_fd", &r);

    /* The same state through the model functions, without and with a passive fibre force
     * of 250 N: the first is the single call's, the second's shortening heat has
     * alpha = 0.16 FISO FMAX ACT + 0.18 (FCE + FPE). */
    MetabMuscle fd_muscle = {35, 0.5, 2000};
    MetabMuscleState fd_states[2] = {
        {0.9, 0.6, 0.088, 0.08, -0.3, 700, 0.8, 0},
        {0.9, 0.6, 0.088, 0.08, -0.3, 700, 0.8, 250},
    };
    MetabRates fd_out[2];
    MetabMuscle fd_muscles[2] = {fd_muscle, fd_muscle};
    CHECK(metab_energy_rates_batch(&fd, fd_muscles, fd_states, 2, fd_out) == METAB_OK);
    CHECK(memcmp(&fd_out[0], &r, sizeof r) == 0);
    CHECK(fd_out[1].work_rate == fd_out[0].work_rate);
    CHECK(fd_out[1].sl_heat > fd_out[0].sl_heat);
    print_rates("batch_bhargava04_fd_passive", &fd_out[1]);
    fd_states[1].fpe_n = -1;
    CHECK(metab_energy_rates_batch(&fd, fd_muscles, fd_states, 2, fd_out) ==
          METAB_ERROR_INVALID_ARGUMENT);
    printf("error_fpe %s\n", metab_last_error());
    CHECK(strstr(metab_last_error(), "muscle 1") && strstr(metab_last_error(), "fpe_n"));

    printf("failures %d\n", failures);
    return failures == 0 ? 0 : 1;
}
