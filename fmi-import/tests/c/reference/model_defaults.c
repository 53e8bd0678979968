/*
 * The model hooks (model.h) a model does not have, as weak definitions that a model's own
 * definition replaces: no variables of a type, scalar Real variables, and for Model Exchange
 * no states, indicators or discrete update. Compiled with either entry-point base.
 */
#include <stddef.h>

#include "model.h"

#define WEAK __attribute__((weak))
WEAK size_t model_real_elements(unsigned vr) {
    (void)vr;
    return 1;
}
WEAK ModelStatus model_get_integer(const void *m, unsigned vr, int *value) {
    (void)m, (void)vr, (void)value;
    return MODEL_UNKNOWN_VR;
}
WEAK ModelStatus model_get_boolean(const void *m, unsigned vr, int *value) {
    (void)m, (void)vr, (void)value;
    return MODEL_UNKNOWN_VR;
}
WEAK ModelStatus model_get_string(const void *m, unsigned vr, const char **value) {
    (void)m, (void)vr, (void)value;
    return MODEL_UNKNOWN_VR;
}
WEAK ModelStatus model_get_binary(const void *m, unsigned vr, const unsigned char **value,
                                  size_t *size) {
    (void)m, (void)vr, (void)value, (void)size;
    return MODEL_UNKNOWN_VR;
}
WEAK ModelStatus model_set_integer(void *m, ModelPhase phase, unsigned vr, int value) {
    (void)m, (void)phase, (void)vr, (void)value;
    return MODEL_UNKNOWN_VR;
}
WEAK ModelStatus model_set_boolean(void *m, ModelPhase phase, unsigned vr, int value) {
    (void)m, (void)phase, (void)vr, (void)value;
    return MODEL_UNKNOWN_VR;
}
WEAK ModelStatus model_set_string(void *m, ModelPhase phase, unsigned vr, const char *value) {
    (void)m, (void)phase, (void)vr, (void)value;
    return MODEL_UNKNOWN_VR;
}
WEAK ModelStatus model_set_binary(void *m, ModelPhase phase, unsigned vr,
                                  const unsigned char *value, size_t size) {
    (void)m, (void)phase, (void)vr, (void)value, (void)size;
    return MODEL_UNKNOWN_VR;
}
#ifdef MODEL_EXCHANGE
WEAK void model_get_states(const void *m, double x[]) { (void)m, (void)x; }
WEAK void model_set_states(void *m, const double x[]) { (void)m, (void)x; }
WEAK void model_derivatives(const void *m, double t, double dx[]) { (void)m, (void)t, (void)dx; }
WEAK void model_indicators(const void *m, double t, double z[]) { (void)m, (void)t, (void)z; }
WEAK void model_event(void *m, double t, int *changed, double *next, int *terminate) {
    (void)m, (void)t, (void)changed, (void)next, (void)terminate;
}
#endif

