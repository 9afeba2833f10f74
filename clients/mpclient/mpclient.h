/*
 * mpclient.h - C client library for medialpartd's JSON-lines protocol
 * (libmedialpart-client; see proto/PROTOCOL.md).
 *
 * Blocking and single-threaded: connect, submit layers or whole parts,
 * then mpc_run() reads the events and calls your callback for each
 * (accepted, robots, progress, result, error) until every submitted job
 * has its terminal event.  If the connection drops, mpc_run reconnects
 * and resubmits the jobs still open (ids are idempotent: terminal events
 * already seen are not reported twice).  Strings passed in are copied;
 * event fields are valid during the callback only.
 */
#ifndef MPCLIENT_H
#define MPCLIENT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mpc_client mpc_client;

typedef enum mpc_kind {
    MPC_ACCEPTED, MPC_ROBOTS, MPC_PROGRESS, MPC_RESULT, MPC_ERROR, MPC_OTHER,
    MPC_LAYER,   /* a mesh's layer: result (or code/message, or neither when empty), robots */
    MPC_SUMMARY  /* a mesh's summary (line): the job is done */
} mpc_kind;

typedef struct mpc_event {
    mpc_kind kind;
    const char *id;          /* the job's id as given to mpc_submit */
    long layer;              /* layer index for parts, -1 otherwise */
    const char *line;        /* the whole event, JSON text */
    const char *result;      /* MPC_RESULT, MPC_LAYER: the result object, JSON text */
    int robots;              /* MPC_ROBOTS, MPC_RESULT */
    int generation, generations; /* MPC_PROGRESS */
    double best;             /* MPC_PROGRESS: objective, mm^4 */
    const char *code, *message; /* MPC_ERROR, MPC_LAYER (a layer that failed) */
} mpc_event;

typedef void (*mpc_event_fn)(void *user, const mpc_event *e);

/* Connects to "host:port" within timeout_ms.  Returns NULL with err filled
 * on failure.  token may be NULL (no auth) or the daemon's auth_token. */
mpc_client *mpc_connect(const char *hostport, int timeout_ms, const char *token, mpc_event_fn cb, void *user,
                        char *err, size_t errlen);

/* Submits one layer (a layer JSON object as text: GeoJSON geometry or
 * {"geometry":..,"z":..}); params_json is a JSON object text or NULL.
 * Returns 0, or -1 (not connected, bad JSON, id in use; err filled). */
int mpc_submit(mpc_client *c, const char *id, const char *layer_json, const char *params_json, int publish);

/* Submits a whole part: n layers, one job each, tagged with their index. */
int mpc_submit_part(mpc_client *c, const char *id, const char *const *layers_json, size_t n, const char *params_json);

/* Submits a mesh (STL, OBJ or OFF bytes) to be cut into layers and
 * partitioned: slicing_json holds the request's slicing members
 * ({"layer_height":..,"first_z":..,"z":[..],"axis":..}, or NULL for the
 * defaults).  Events: MPC_ACCEPTED, one MPC_LAYER per layer, MPC_SUMMARY
 * (or one MPC_ERROR when refused as a whole). */
int mpc_submit_mesh(mpc_client *c, const char *id, const void *mesh, size_t len, const char *slicing_json,
                    const char *params_json);

/* Asks the daemon to cancel job id (its error event "canceled" follows). */
int mpc_cancel(mpc_client *c, const char *id);

/* Reads and dispatches events until no job is open, or timeout_ms passes
 * (-1 = no limit).  Returns 0 when all are done, 1 on timeout, -1 when the
 * daemon stayed unreachable (after reconnect attempts; err filled). */
int mpc_run(mpc_client *c, int timeout_ms);

/* A daemon silent for ms (no byte at all) while jobs are open is taken
 * for hung: mpc_run drops the connection, reconnects (a balancer sends it
 * to another daemon) and resubmits the open jobs, their terminal events
 * reported once.  0 (the default) = wait for ever.  mpc_silences counts
 * the connections given up so. */
void mpc_set_silence(mpc_client *c, int ms);
long mpc_silences(const mpc_client *c);

size_t mpc_open_jobs(const mpc_client *c);
long mpc_resubmissions(const mpc_client *c);
const char *mpc_last_error(const mpc_client *c);

/* Closes the connection and frees c (NULL is a no-op). */
void mpc_close(mpc_client *c);

#ifdef __cplusplus
}
#endif
#endif
