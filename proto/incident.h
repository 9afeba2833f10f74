/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * incident.h - a layer the core failed on, saved for its bug report.
 *
 * When the core answers MP_EINTERNAL (a result that broke its own
 * invariants), the CLI and the daemon save the layer and the parameters
 * as one GeoJSON Feature (properties: medialpart version, code, message,
 * params) in ${TMPDIR:-/tmp}/medialpart-internal-XXXXXX.json, and the
 * error message names that file: it reproduces the failure with
 * `medialpart partition FILE` and the same parameters.
 */
#ifndef MP_PROTO_INCIDENT_H
#define MP_PROTO_INCIDENT_H

#include "medialpart.h"

/* If err->code is MP_EINTERNAL, saves in (with p) and appends "; layer
 * saved to PATH" to err->msg (or why it could not be saved).  Otherwise
 * does nothing. */
void mp_proto_incident(const mp_layer_in *in, const mp_params *p, mp_error *err);

#endif
