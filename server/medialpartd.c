/*
 * medialpartd.c - the daemon's entry point: configuration, the event loop,
 * the listeners, signals and the graceful drain.
 *
 * SIGTERM/SIGINT: stop accepting, answer new requests "shutting_down",
 * let queued and running jobs finish for drain_timeout_ms, then cancel
 * what is left (each gets its terminal event), flush every reply, exit 0.
 * A second signal cancels at once.
 */
#define _POSIX_C_SOURCE 200809L
#include <event2/event.h>
#include <event2/thread.h>
#include <jansson.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "conn.h"
#include "http.h"
#include "jsonmem.h"
#include "log.h"
#include "modbus.h"
#include "srv.h"
#include "tcp.h"

typedef struct daemon {
    mp_srv s;
    mp_conns *conns;
    mp_tcp *tcp;
    mp_http *http;
    struct event *drain_timer;
    int64_t drain_start;
    int canceled, signals;
} daemon_t;

static void on_drain_tick(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    daemon_t *d = arg;
    int64_t waited = mp_now_ns() - d->drain_start, limit = (int64_t)d->s.cfg.drain_timeout_ms * 1000000;
    if (d->s.live_jobs == 0 && mp_http_active(d->http) == 0 && mp_conns_unsent(d->conns) == 0) {
        mp_log(MP_LOG_INFO, "drained after %.0f ms; exiting", (double)waited / 1e6);
        event_base_loopexit(d->s.base, NULL);
        return;
    }
    if (!d->canceled && waited > limit) {
        mp_log(MP_LOG_WARN, "drain timeout (%ld ms): canceling %ld jobs", d->s.cfg.drain_timeout_ms, d->s.live_jobs);
        mp_srv_cancel_all(&d->s);
        d->canceled = 1;
    }
    if (waited > limit + 10000000000LL) { /* clients that never read their replies */
        mp_log(MP_LOG_WARN, "replies still unsent 10 s after the drain timeout; exiting");
        event_base_loopexit(d->s.base, NULL);
    }
}

static void on_signal(evutil_socket_t sig, short what, void *arg)
{
    (void)what;
    daemon_t *d = arg;
    if (d->signals++) {
        mp_log(MP_LOG_WARN, "signal %d again: canceling every job", (int)sig);
        mp_srv_cancel_all(&d->s);
        d->canceled = 1;
        return;
    }
    mp_log(MP_LOG_INFO, "signal %d: draining (%ld jobs in flight, up to %ld ms)", (int)sig, d->s.live_jobs,
           d->s.cfg.drain_timeout_ms);
    d->s.draining = 1;
    d->drain_start = mp_now_ns();
    mp_tcp_stop_accepting(d->tcp);
    struct timeval tv = {0, 50000};
    event_add(d->drain_timer, &tv);
}

/* Descriptors kept out of the connection caps: stdio, the listeners, the
 * event loop's own, the parser's and the workers' wake-ups, the spare kept
 * for EMFILE, log and ports files, the Modbus bridge and its PLCs. */
#define FD_RESERVE (32 + MP_MODBUS_MAX_PLCS)

/* The connection caps must fit RLIMIT_NOFILE with FD_RESERVE to spare, so
 * that a flood of connections never takes the descriptors a ping, a probe
 * or the bridge needs: the soft limit is raised towards the hard one as
 * far as needed, and where that is not enough both caps shrink in
 * proportion (logged). */
static void fit_fd_limit(mp_srv_config *cfg)
{
    struct rlimit rl;
    if (getrlimit(RLIMIT_NOFILE, &rl) != 0) return;
    rlim_t want = (rlim_t)(cfg->max_connections + cfg->max_http_connections + FD_RESERVE);
    if (rl.rlim_cur != RLIM_INFINITY && rl.rlim_cur < want) {
        struct rlimit up = rl;
        up.rlim_cur = rl.rlim_max == RLIM_INFINITY || rl.rlim_max > want ? want : rl.rlim_max;
        if (setrlimit(RLIMIT_NOFILE, &up) == 0) rl = up;
    }
    if (rl.rlim_cur == RLIM_INFINITY || rl.rlim_cur >= want) return;
    long room = (long)rl.rlim_cur - FD_RESERVE, total = cfg->max_connections + cfg->max_http_connections;
    if (room < 2) room = 2;
    long tcp = cfg->max_connections * room / total, http = room - tcp;
    if (tcp < 1) tcp = 1, http = room - 1;
    if (http < 1) http = 1, tcp = room - 1;
    mp_log(MP_LOG_WARN, "RLIMIT_NOFILE is %ld: max_connections %ld -> %ld and max_http_connections %ld -> %ld "
                        "(%d descriptors kept in reserve); raise the limit (systemd LimitNOFILE=) for more",
           (long)rl.rlim_cur, cfg->max_connections, tcp, cfg->max_http_connections, http, FD_RESERVE);
    cfg->max_connections = tcp, cfg->max_http_connections = http;
}

static int write_ports(const char *path, int tcp, int http, int modbus)
{
    char tmp[600];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) return -1;
    fprintf(f, "tcp=%d\nhttp=%d\nmodbus=%d\n", tcp, http, modbus);
    if (fclose(f) != 0) return -1;
    return rename(tmp, path);
}

int main(int argc, char **argv)
{
    mp_srv_config cfg;
    char msg[512];
    mp_proto_json_install(); /* before any thread: out of memory reads as out_of_memory (jsonmem.h) */
    mp_srv_config_defaults(&cfg);
    int rc = mp_srv_config_args(&cfg, argc, argv, msg, sizeof msg);
    if (rc > 0) return 0;
    if (rc < 0) {
        fprintf(stderr, "medialpartd: %s\n", msg);
        return 2;
    }
    mp_log_set_level((mp_log_level)mp_log_parse_level(cfg.log_level));
    mp_log_set_json(!strcmp(cfg.log_format, "json"));
    signal(SIGPIPE, SIG_IGN);
    fit_fd_limit(&cfg);
    json_object_seed(0); /* before any thread: jansson's hash seed */
    evthread_use_pthreads();
    daemon_t d;
    memset(&d, 0, sizeof d);
    struct event_base *base = event_base_new();
    if (!base || mp_srv_init(&d.s, &cfg, base) != 0 || !(d.conns = mp_conns_new(&d.s))) return 1;
    int tport = 0, hport = 0, mport = 0, mfail = 0;
    if (cfg.tcp[0] && !(d.tcp = mp_tcp_start(&d.s, d.conns, cfg.tcp, &tport))) return 1;
    d.s.tcp_port = tport;
    if (cfg.http[0] && !(d.http = mp_http_start(&d.s, d.conns, cfg.http, &hport))) return 1;
    mp_modbus *bridge = mp_modbus_start(&d.s, &mport, &mfail);
    if (mfail) return 1;
    struct event *sigterm = evsignal_new(base, SIGTERM, on_signal, &d), *sigint = evsignal_new(base, SIGINT, on_signal, &d);
    d.drain_timer = event_new(base, -1, EV_PERSIST, on_drain_tick, &d);
    if (!sigterm || !sigint || !d.drain_timer) return 1;
    if (event_add(sigterm, NULL) || event_add(sigint, NULL)) return 1;
    mp_log(MP_LOG_INFO, "medialpartd %s: %ld workers, queue %ld, tcp %s port %d, http %s port %d%s", MP_VERSION,
           d.s.cfg.workers, cfg.queue, cfg.tcp[0] ? cfg.tcp : "off", tport, cfg.http[0] ? cfg.http : "off", hport,
           cfg.auth_token[0] ? ", token required" : "");
    if (cfg.ports_file[0] && write_ports(cfg.ports_file, tport, hport, mport) != 0)
        mp_log(MP_LOG_WARN, "cannot write the ports file %s", cfg.ports_file);
    event_base_dispatch(base);
    mp_modbus_stop(bridge);
    mp_conns_free(d.conns); /* every connection (their jobs end) before the front ends */
    mp_tcp_free(d.tcp);
    mp_http_free(d.http);
    mp_srv_fini(&d.s);
    event_free(sigterm);
    event_free(sigint);
    event_free(d.drain_timer);
    event_base_free(base);
    libevent_global_shutdown();
    return 0;
}
