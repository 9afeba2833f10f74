/*
 * config.c - option table, file and flag parsing (config.h).
 */
#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "addr.h"
#include "log.h"
#include "medialpart.h"

typedef enum { T_LONG, T_STR } kind;

typedef struct option {
    const char *name;
    kind type;
    size_t off, size; /* field offset; buffer size for strings */
    long def, min, max;
    const char *sdef, *help;
} option;

#define L(name, def, min, max, help) {#name, T_LONG, offsetof(mp_srv_config, name), 0, def, min, max, NULL, help}
#define S(name, def, help) {#name, T_STR, offsetof(mp_srv_config, name), sizeof(((mp_srv_config *)0)->name), 0, 0, 0, def, help}

static const option table[] = {
    S(tcp, "127.0.0.1:7878", "JSON-lines listener HOST:PORT (port 0 = any free port, \"\" = off)"),
    S(http, "127.0.0.1:7879", "HTTP listener HOST:PORT (port 0 = any free port, \"\" = off)"),
    L(workers, 0, 0, 256, "worker threads (0 = one per core)"),
    L(queue, 4096, 1, 1000000, "jobs waiting for a worker, at most; more get 'busy' (a request with more layers gets 'too_large')"),
    L(max_request_bytes, 16 << 20, 1024, 1L << 30, "bytes of one request line or HTTP body"),
    L(max_connections, 1024, 1, 100000, "TCP connections at once; a newcomer replaces the stalest idle one, else is refused"),
    L(max_http_connections, 256, 1, 100000, "HTTP connections at once (same rule)"),
    L(max_layers, 10000, 1, 1000000, "layers in one request (a mesh: the layers it is cut into)"),
    L(max_mesh_triangles, 2000000, 1, 5000000, "triangles of one mesh (POST /v1/parts, partition_mesh); its bytes count against max_request_bytes"),
    L(max_inflight, 0, 0, 100000000, "jobs queued or running for one client (a TCP connection, or an HTTP client address); 0 = three quarters of the queue plus the workers, so that one client never fills the queue"),
    L(idle_timeout_ms, 300000, 100, 86400000, "close a TCP connection idle this long (no job, no data)"),
    L(read_timeout_ms, 10000, 100, 3600000, "a request (line, or HTTP headers and body) must be complete this long after its first byte, plus 1 s per MiB"),
    L(write_timeout_ms, 30000, 100, 3600000, "close a connection whose unsent output moves for none of this long"),
    L(max_work, 60000000, 100000, 1000000000000000L, "cost model: a layer whose placement needs more face evaluations is refused 'too_large' before it starts (6e7 = a few seconds)"),
    L(max_deadline_ms, 600000, 0, 86400000, "default and cap of a job's deadline_ms (0 = none)"),
    L(drain_timeout_ms, 30000, 0, 3600000, "on SIGTERM, time running jobs get before they are canceled"),
    L(progress_ms, 250, 0, 60000, "progress events per job at most this often"),
    L(max_gcode_bytes, 128L << 20, 1 << 16, 1L << 34, "G-code of one part (partition_mesh \"gcode\": true, POST /v1/parts?gcode=1), all robots; past it the part gets 'too_large' and no programs"),
    L(max_output_bytes, 256L << 20, 1 << 16, 1L << 34, "unsent output of one connection before it is dropped"),
    L(max_buffered_bytes, 512L << 20, 1 << 20, 1L << 36, "input and output held by all connections; past it the greediest is dropped"),
    S(log_level, "info", "error, warn, info or debug"),
    S(log_format, "text", "text, or json: one JSON object per line (ts, level, msg)"),
    S(cors_origin, "", "HTTP: let pages from this origin call the API (Access-Control-Allow-Origin; \"*\" = any; \"\" = none)"),
    S(auth_token, "", "shared token: HTTP 'Authorization: Bearer', TCP {\"op\":\"hello\"} first (\"\" = none); make it long and random: wrong ones are throttled per address, the right one is never refused. The Modbus bridge does not check it: keep modbus_listen on loopback or a PLC network"),
    S(proxy_from, "", "comma-separated addresses of balancers (HAProxy send-proxy-v2) whose connections may start with a PROXY protocol v2 header: the client's address it names is used for logs, the token lockout and the client's share"),
    S(ports_file, "", "write the bound ports to this file (tcp=, http=, modbus= lines)"),
    S(modbus_mode, "off", "Modbus TCP bridge: off, server (the PLC polls us) or client (we write to the PLC)"),
    S(modbus_listen, "127.0.0.1:1502", "server mode: HOST:PORT to listen on"),
    S(modbus_target, "", "client mode: the PLC's HOST:PORT"),
    L(modbus_unit, 1, 0, 255, "Modbus unit id"),
    L(modbus_base, 0, 0, 65535 - 201, "first holding register of the block"),
    S(modbus_publish, "tagged", "publish jobs with \"publish\": true (tagged) or every job (all)"),
    L(modbus_idle_timeout_ms, 60000, 100, 86400000, "server mode: close a PLC connection silent this long"),
};
#define NOPT (sizeof table / sizeof table[0])

void mp_srv_config_defaults(mp_srv_config *c)
{
    memset(c, 0, sizeof *c);
    for (size_t k = 0; k < NOPT; k++) {
        char *field = (char *)c + table[k].off;
        if (table[k].type == T_LONG) *(long *)field = table[k].def;
        else snprintf(field, table[k].size, "%s", table[k].sdef);
    }
}

/* Finds an option, accepting '-' for '_'. */
static const option *find(const char *name, size_t len)
{
    for (size_t k = 0; k < NOPT; k++) {
        const char *n = table[k].name;
        size_t i = 0;
        while (i < len && n[i] && (n[i] == name[i] || (n[i] == '_' && name[i] == '-'))) i++;
        if (i == len && !n[i]) return &table[k];
    }
    return NULL;
}

static int set(mp_srv_config *c, const option *o, const char *value, char *msg, size_t len)
{
    char *field = (char *)c + o->off;
    if (o->type == T_STR) {
        if (strlen(value) >= o->size) return snprintf(msg, len, "%s: longer than %zu bytes", o->name, o->size - 1), -1;
        snprintf(field, o->size, "%s", value);
        int is_addr = !strcmp(o->name, "tcp") || !strcmp(o->name, "http") || !strcmp(o->name, "modbus_listen") ||
                      !strcmp(o->name, "modbus_target");
        mp_addr a;
        char why[200];
        if (is_addr && value[0] && mp_addr_parse(value, &a, why, sizeof why))
            return snprintf(msg, len, "%s: %s", o->name, why), -1;
        if (!strcmp(o->name, "log_format") && strcmp(value, "text") && strcmp(value, "json"))
            return snprintf(msg, len, "log_format: '%s' is not text or json", value), -1;
        if (!strcmp(o->name, "log_level") && mp_log_parse_level(value) < 0)
            return snprintf(msg, len, "log_level: '%s' is not error, warn, info or debug", value), -1;
        if (!strcmp(o->name, "modbus_mode") && strcmp(value, "off") && strcmp(value, "server") && strcmp(value, "client"))
            return snprintf(msg, len, "modbus_mode: '%s' is not off, server or client", value), -1;
        if (!strcmp(o->name, "modbus_publish") && strcmp(value, "tagged") && strcmp(value, "all"))
            return snprintf(msg, len, "modbus_publish: '%s' is not tagged or all", value), -1;
        return 0;
    }
    char *end;
    errno = 0;
    long v = strtol(value, &end, 10);
    if (errno || end == value || *end || v < o->min || v > o->max)
        return snprintf(msg, len, "%s: expected an integer in [%ld, %ld], got '%s'", o->name, o->min, o->max, value), -1;
    *(long *)field = v;
    return 0;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
    return s;
}

int mp_srv_config_file(mp_srv_config *c, const char *path, char *msg, size_t len)
{
    FILE *f = fopen(path, "r");
    if (!f) return snprintf(msg, len, "cannot open config '%s'", path), -1;
    char line[1024];
    int no = 0, rc = 0;
    while (rc == 0 && fgets(line, sizeof line, f)) {
        no++;
        char *hash = strchr(line, '#');
        if (hash) *hash = 0;
        char *s = trim(line);
        if (!*s) continue;
        char *eq = strchr(s, '=');
        if (!eq) {
            snprintf(msg, len, "%s:%d: expected key = value", path, no);
            rc = -1;
            break;
        }
        *eq = 0;
        char *key = trim(s), *value = trim(eq + 1);
        size_t vl = strlen(value);
        if (vl >= 2 && value[0] == '"' && value[vl - 1] == '"') value[vl - 1] = 0, value++;
        const option *o = find(key, strlen(key));
        char why[256];
        if (!o) {
            snprintf(msg, len, "%s:%d: unknown option '%s'", path, no, key);
            rc = -1;
        } else if (set(c, o, value, why, sizeof why)) {
            snprintf(msg, len, "%s:%d: %s", path, no, why);
            rc = -1;
        }
    }
    fclose(f);
    return rc;
}

void mp_srv_config_print(const mp_srv_config *c, void *file)
{
    FILE *f = file;
    for (size_t k = 0; k < NOPT; k++) {
        const char *field = (const char *)c + table[k].off;
        fprintf(f, "# %s\n", table[k].help);
        if (table[k].type == T_LONG)
            fprintf(f, "%s = %ld\n\n", table[k].name, *(const long *)field);
        else
            fprintf(f, "%s = \"%s\"\n\n", table[k].name, field);
    }
}

static void usage(void)
{
    mp_srv_config d;
    mp_srv_config_defaults(&d);
    printf("usage: medialpartd [--config FILE] [--OPTION VALUE]...\n\n"
           "The medialpart daemon: partitions printing layers for C3DP cells over a\n"
           "JSON-lines TCP protocol and HTTP (see proto/PROTOCOL.md).\n\n"
           "options (also valid as 'key = value' lines in the config file):\n");
    for (size_t k = 0; k < NOPT; k++) {
        char flag[64];
        snprintf(flag, sizeof flag, "--%s", table[k].name);
        for (char *p = flag + 2; *p; p++)
            if (*p == '_') *p = '-';
        if (table[k].type == T_LONG)
            printf("  %-22s %s (default %ld)\n", flag, table[k].help, table[k].def);
        else
            printf("  %-22s %s (default \"%s\")\n", flag, table[k].help, table[k].sdef);
    }
    printf("  %-22s read options from FILE first\n  %-22s print this help\n  %-22s print the version\n"
           "  %-22s print a config file with every option and its default\n",
           "--config FILE", "--help", "--version", "--print-config");
    printf("\nEvery option can also come from the environment as MEDIALPARTD_<OPTION>\n"
           "(MEDIALPARTD_AUTH_TOKEN, MEDIALPARTD_MAX_LAYERS, ...): the config file first,\n"
           "then the environment, then the flags.\n");
}

/* MEDIALPARTD_<OPTION> variables (MEDIALPARTD_AUTH_TOKEN, ...): after the
 * config file, before the flags, so a Kubernetes Secret can hold the
 * token. */
static int config_env(mp_srv_config *c, char *msg, size_t len)
{
    for (size_t k = 0; k < NOPT; k++) {
        char var[64] = "MEDIALPARTD_";
        size_t n = strlen(var);
        for (const char *p = table[k].name; *p && n + 1 < sizeof var; p++) var[n++] = (char)toupper((unsigned char)*p);
        var[n] = 0;
        const char *v = getenv(var);
        char why[256];
        if (v && set(c, &table[k], v, why, sizeof why)) return snprintf(msg, len, "%s: %s", var, why), -1;
    }
    return 0;
}

int mp_srv_config_args(mp_srv_config *c, int argc, char **argv, char *msg, size_t len)
{
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return usage(), 1;
        if (!strcmp(argv[i], "--version")) return printf("medialpartd %s\n", MP_VERSION), 1;
        if (!strcmp(argv[i], "--config")) {
            if (i + 1 >= argc) return snprintf(msg, len, "--config needs a file"), -1;
            if (mp_srv_config_file(c, argv[i + 1], msg, len)) return -1;
        }
    }
    if (config_env(c, msg, len)) return -1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--config")) {
            i++;
            continue;
        }
        if (!strcmp(argv[i], "--print-config")) return mp_srv_config_print(c, stdout), 1;
        if (strncmp(argv[i], "--", 2)) return snprintf(msg, len, "unexpected argument '%s' (see --help)", argv[i]), -1;
        const char *name = argv[i] + 2, *eq = strchr(name, '=');
        const option *o = find(name, eq ? (size_t)(eq - name) : strlen(name));
        if (!o) return snprintf(msg, len, "unknown option '%s' (see --help)", argv[i]), -1;
        const char *value = eq ? eq + 1 : i + 1 < argc ? argv[++i] : NULL;
        if (!value) return snprintf(msg, len, "%s needs a value", argv[i]), -1;
        if (set(c, o, value, msg, len)) return -1;
    }
    return 0;
}
