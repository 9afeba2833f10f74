/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * errors.h - internal helpers for mp_error and for the interrupt checks that
 * long loops make (cancel flag, deadline).
 */
#ifndef MP_ERRORS_H
#define MP_ERRORS_H

#include "medialpart.h"

#define MP_PI 3.14159265358979323846

/* A macro's value as a string literal. */
#define MP_STR(x) MP__STR(x)
#define MP__STR(x) #x

/* Short internal name for mp_error_set (medialpart.h). */
#define mp__seterr mp_error_set

/* Monotonic clock in nanoseconds. */

/* MP_OK, or MP_ECANCELED / MP_EDEADLINE (with err filled) when the context
 * asks the computation to stop.  ctx may be NULL. */
int mp__interrupted(const mp_ctx *ctx, mp_error *err);

#endif
