/*
 * derivatives.c - fmi2GetDirectionalDerivative: dvUnknown = (d unknowns / d knowns) dvKnown.
 *
 * pythonfmu 0.7.0 has none (its fmi2GetDirectionalDerivative only logs), so the shim answers it from the
 * slave's partials, which the slave gives at hidden value references through pythonfmu's fmi2GetReal
 * (abs_fmu/derivatives.py):
 *
 *     PARTIALS_BASE + output_vr * VR_SPAN + input_vr  ->  d output / d input now
 *
 * The shim asks only for the pairs the modelDescription declares as direct dependencies
 * (MODEL_DEPENDENCIES of model_table.h, from ModelStructure/Outputs): every other partial of an output
 * in an input is 0 by that declaration. All of a call's pairs go in one fmi2GetReal, so a call costs one
 * crossing into Python whatever its size.
 *
 * Co-simulation (FMI 2.0 section 4.2.1): the unknowns are outputs, the knowns inputs, all Real. Every
 * argument is checked before pythonfmu is called (NULL arrays, sizes no call can have, unknown or
 * wrong value references): a refused call writes nothing and says why.
 */
#include "shim.h"

#include <stdio.h>

#ifndef MODEL_DEPENDENCIES
#error "compile with -include model_table.h (abs_cosim.build generates it)"
#endif

/* abs_fmu/derivatives.py's PARTIALS_BASE and VR_SPAN */
#define PARTIALS_BASE (1u << 30)
#define VR_SPAN (1u << 15)

typedef struct {
    fmi2ValueReference output, input;
} Dependency;

#define PAIR(output_vr, input_vr) {output_vr, input_vr},
static const Dependency DEPENDENCIES[] = {MODEL_DEPENDENCIES(PAIR){0, 0}};
#undef PAIR
#define N_SLOTS (sizeof(DEPENDENCIES) / sizeof(DEPENDENCIES[0])) /* the pairs and the end marker */
static const size_t dependency_count = N_SLOTS - 1;

/* The index of (output, input) in DEPENDENCIES, or -1: output does not depend on input directly. */
static long dependency_index(fmi2ValueReference output, fmi2ValueReference input)
{
    size_t d;

    for (d = 0; d < dependency_count; d++)
        if (DEPENDENCIES[d].output == output && DEPENDENCIES[d].input == input)
            return (long)d;
    return -1;
}

/* 1 if every vr[] is a Real variable of the causality the call needs, else 0 with the reason in why. */
static int check_variables(const char *array, const fmi2ValueReference vr[], size_t n, Causality causality,
                           char *why, size_t why_size)
{
    size_t i;

    for (i = 0; i < n; i++) {
        const ModelVariable *v = model_variable(vr[i]);
        if (v == NULL || vr[i] >= VR_SPAN) {
            snprintf(why, why_size, "fmi2GetDirectionalDerivative: unknown value reference %u (%s[%zu]): this "
                     "FMU's are in its modelDescription.xml", vr[i], array, i);
            return 0;
        }
        if (v->type != TYPE_Real || v->causality != causality) {
            snprintf(why, why_size, "fmi2GetDirectionalDerivative: %s[%zu] = %u (%s) is a %s, %s, not a Real %s "
                     "(co-simulation: the unknowns are outputs, the knowns inputs)", array, i, vr[i], v->name,
                     type_name(v->type), causality_name(v->causality), causality == CAUSALITY_output ? "output" : "input");
            return 0;
        }
    }
    return 1;
}

fmi2Status directional_derivative(fmi2Component inner_c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                  const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                  fmi2Real dvUnknown[], char *why, size_t why_size)
{
    /* more value references than any sane call: a size beyond it is garbage, not a request */
    const size_t most = 16 * (model_variable_count + 1);
    fmi2ValueReference asked[N_SLOTS];
    fmi2Real partial[N_SLOTS];
    long slot[N_SLOTS]; /* dependency index -> its place in asked[], or -1 */
    size_t i, j, n_asked = 0;
    fmi2Status status = fmi2OK;

    if (!PROVIDES_DIRECTIONAL_DERIVATIVE) {
        snprintf(why, why_size, "fmi2GetDirectionalDerivative is not supported: this FMU has "
                 "providesDirectionalDerivative=\"false\"");
        return fmi2Error;
    }
    if (nUnknown > most || nKnown > most) {
        snprintf(why, why_size, "fmi2GetDirectionalDerivative: nUnknown = %zu, nKnown = %zu: at most %zu each "
                 "(this FMU has %zu variables)", nUnknown, nKnown, most, model_variable_count);
        return fmi2Error;
    }
    if (nUnknown == 0)
        return fmi2OK;
    if (vUnknown_ref == NULL || dvUnknown == NULL || (nKnown > 0 && (vKnown_ref == NULL || dvKnown == NULL))) {
        snprintf(why, why_size, "fmi2GetDirectionalDerivative: argument %s must not be NULL",
                 vUnknown_ref == NULL ? "vUnknown_ref" : dvUnknown == NULL ? "dvUnknown" :
                 vKnown_ref == NULL ? "vKnown_ref" : "dvKnown");
        return fmi2Error;
    }
    if (!check_variables("vUnknown_ref", vUnknown_ref, nUnknown, CAUSALITY_output, why, why_size) ||
        !check_variables("vKnown_ref", vKnown_ref, nKnown, CAUSALITY_input, why, why_size))
        return fmi2Error;

    for (i = 0; i < N_SLOTS; i++)
        slot[i] = -1;
    for (i = 0; i < nUnknown; i++)
        for (j = 0; j < nKnown; j++) {
            long d = dependency_index(vUnknown_ref[i], vKnown_ref[j]);
            if (d >= 0 && slot[d] < 0) {
                slot[d] = (long)n_asked;
                asked[n_asked++] = PARTIALS_BASE + DEPENDENCIES[d].output * VR_SPAN + DEPENDENCIES[d].input;
            }
        }
    if (n_asked > 0) {
        status = inner.GetReal(inner_c, asked, n_asked, partial);
        if (status > fmi2Warning)
            return status; /* the slave said why (its message reached the logger) */
    }
    for (i = 0; i < nUnknown; i++) {
        fmi2Real sum = 0.0;
        for (j = 0; j < nKnown; j++) {
            long d = dependency_index(vUnknown_ref[i], vKnown_ref[j]);
            if (d >= 0)
                sum += partial[slot[d]] * dvKnown[j];
        }
        dvUnknown[i] = sum;
    }
    return status;
}
