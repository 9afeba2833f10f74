/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * config.h - medialpartd's configuration (server config).
 *
 * Table-driven: every option has a name, a type, a default, a range and a
 * help line (config.c).  Sources, later ones winning: built-in defaults, a
 * `key = value` file (--config FILE; '#' starts a comment), command-line
 * flags (--key value, with '-' or '_' in the key).
 */
#ifndef MP_SRV_CONFIG_H
#define MP_SRV_CONFIG_H

#include <stddef.h>
#include <stdint.h>

typedef struct mp_srv_config {
    char tcp[128];          /* HOST:PORT of the JSON-lines listener ("" = off) */
    char http[128];         /* HOST:PORT of the HTTP listener ("" = off) */
    long workers;           /* worker threads; 0 = one per core */
    long queue;             /* queued jobs at most */
    long max_request_bytes; /* one request line or HTTP body */
    long max_connections;   /* TCP connections at once */
    long max_layers;        /* layers per request */
    long max_mesh_triangles; /* triangles of one mesh request */
    long max_work;          /* cost model limit, face evaluations per layer */
    long max_inflight;      /* jobs queued or running per connection */
    long idle_timeout_ms;   /* a TCP connection with no job and no data is closed */
    long read_timeout_ms;   /* a started line or HTTP request must complete within */
    long max_deadline_ms;   /* cap and default for a job's deadline_ms; 0 = none */
    long drain_timeout_ms;  /* SIGTERM: time for running jobs before they are canceled */
    long progress_ms;       /* progress events at most this often per job */
    long max_gcode_bytes;   /* G-code of one part, all robots */
    long max_output_bytes;  /* unsent output per connection before it is dropped */
    long max_buffered_bytes;/* input and output held by all connections together */
    long max_http_connections; /* HTTP connections at once */
    long write_timeout_ms;  /* unsent output that moves for none of this long closes the connection */
    char log_level[16];
    char log_format[8];     /* "text" or "json" */
    char cors_origin[256];  /* Access-Control-Allow-Origin, "" = no CORS headers */
    char auth_token[256];   /* "" = no authentication */
    char proxy_from[512];   /* balancers' addresses whose connections may start with a PROXY v2 header */
    char ports_file[512];   /* write the bound ports here (tests, supervisors) */
    char modbus_mode[16];   /* off | server | client */
    char modbus_listen[128];/* server mode: HOST:PORT */
    char modbus_target[128];/* client mode: the PLC's HOST:PORT */
    long modbus_unit;       /* unit id */
    long modbus_base;       /* first register of the block */
    char modbus_publish[16];/* tagged | all */
    long modbus_idle_timeout_ms; /* server mode: a silent PLC is closed */
} mp_srv_config;

/* Fills c with the built-in defaults. */
void mp_srv_config_defaults(mp_srv_config *c);

/* Applies argv (after defaults): --config FILE is read first, then the
 * other flags.  Returns 0, 1 for --help/--version (already printed), or
 * -1 with msg filled. */
int mp_srv_config_args(mp_srv_config *c, int argc, char **argv, char *msg, size_t len);

/* Reads a key = value file into c.  Returns 0 or -1 with msg naming the
 * line. */
int mp_srv_config_file(mp_srv_config *c, const char *path, char *msg, size_t len);

/* Prints every option with its default (the example config). */
void mp_srv_config_print(const mp_srv_config *c, void *file);

#endif
