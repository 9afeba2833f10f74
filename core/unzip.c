/*
 * unzip.c - zip entries found and inflated in place (unzip.h).
 *
 * The layout is PKWARE's APPNOTE: an end-of-central-directory record
 * (22 bytes and a comment of up to 64 KiB) at the end points to the
 * central directory, whose headers give each entry's name, method, sizes
 * and the offset of its local header; the data follows the local header
 * (its own name and extra field).  Zip64 and encrypted entries are
 * refused with their name.
 */
#include "unzip.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "errors.h"

#define EOCD_SIG 0x06054b50u
#define CDIR_SIG 0x02014b50u
#define LOCAL_SIG 0x04034b50u
#define CHUNK (64u << 10) /* inflated bytes handed to the callback at once */

static unsigned u16(const unsigned char *p)
{
    return (unsigned)p[0] | (unsigned)p[1] << 8;
}

static uint32_t u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

int mp__zip_is(const void *data, size_t len)
{
    return len >= 30 && u32(data) == LOCAL_SIG;
}

/* The end record: the last signature that leaves room for its comment. */
static int end_record(const unsigned char *u, size_t len, size_t *at)
{
    if (len < 22) return 0;
    size_t lo = len > 22 + 65535 ? len - 22 - 65535 : 0;
    for (size_t i = len - 22 + 1; i-- > lo;)
        if (u32(u + i) == EOCD_SIG && i + 22 + u16(u + i + 20) == len) return *at = i, 1;
    return 0;
}

static int same_name(const unsigned char *a, size_t na, const char *b)
{
    if (na && a[0] == '/') a++, na--;
    if (*b == '/') b++;
    size_t nb = strlen(b);
    if (na != nb) return 0;
    for (size_t i = 0; i < na; i++) {
        int x = a[i], y = (unsigned char)b[i];
        if (x >= 'A' && x <= 'Z') x += 32;
        if (y >= 'A' && y <= 'Z') y += 32;
        if (x != y) return 0;
    }
    return 1;
}

/* The data of the entry whose central header is at h, checked. */
static int entry_at(const unsigned char *u, size_t len, size_t h, const char *name, mp__zip_entry *e, mp_error *err)
{
    unsigned flags = u16(u + h + 8), method = u16(u + h + 10);
    uint32_t csize = u32(u + h + 20), usize = u32(u + h + 24), local = u32(u + h + 42);
    if (flags & 1) return mp__seterr(err, MP_EMESH, "zip: %s is encrypted", name);
    if (csize == 0xffffffffu || usize == 0xffffffffu || local == 0xffffffffu)
        return mp__seterr(err, MP_EMESH, "zip: %s is a zip64 entry (over 4 GiB): not read", name);
    if (method != 0 && method != 8)
        return mp__seterr(err, MP_EMESH, "zip: %s is compressed with method %u (only stored and deflated are read)", name,
                          method);
    if ((size_t)local + 30 > len || u32(u + local) != LOCAL_SIG)
        return mp__seterr(err, MP_EMESH, "zip: %s's local header (offset %lu) is not in the file", name,
                          (unsigned long)local);
    size_t data = (size_t)local + 30 + u16(u + local + 26) + u16(u + local + 28);
    if (data > len || csize > len - data)
        return mp__seterr(err, MP_EMESH, "zip: %s's %lu bytes (offset %zu) run past the file's end (%zu bytes)", name,
                          (unsigned long)csize, data, len);
    *e = (mp__zip_entry){data, csize, usize, (int)method};
    return MP_OK;
}

int mp__zip_find(const void *data, size_t len, const char *name, mp__zip_entry *e, int *found, mp_error *err)
{
    const unsigned char *u = data;
    size_t end;
    *found = 0;
    if (!end_record(u, len, &end)) return mp__seterr(err, MP_EMESH, "zip: no end of central directory (truncated?)");
    size_t n = u16(u + end + 10), at = u32(u + end + 16), size = u32(u + end + 12);
    if (at > end || size > end - at)
        return mp__seterr(err, MP_EMESH, "zip: the central directory (offset %zu, %zu bytes) is not in the file", at, size);
    for (size_t k = 0; k < n; k++) {
        if (at + 46 > end || u32(u + at) != CDIR_SIG)
            return mp__seterr(err, MP_EMESH, "zip: central directory entry %zu of %zu is not where it should be", k, n);
        size_t nlen = u16(u + at + 28), next = at + 46 + nlen + u16(u + at + 30) + u16(u + at + 32);
        if (next > end) return mp__seterr(err, MP_EMESH, "zip: central directory entry %zu runs past its end", k);
        if (same_name(u + at + 46, nlen, name)) {
            *found = 1;
            return entry_at(u, len, at, name, e, err);
        }
        at = next;
    }
    return MP_OK;
}

/* zlib's allocations through the core's malloc. */
static voidpf zalloc(voidpf opaque, uInt items, uInt size)
{
    (void)opaque;
    return size && items > SIZE_MAX / size ? NULL : malloc((size_t)items * size);
}

static void zfree(voidpf opaque, voidpf p)
{
    (void)opaque;
    free(p);
}

static int stored(const unsigned char *p, size_t n, size_t max, int (*fn)(void *, const char *, size_t, mp_error *),
                  void *user, mp_error *err)
{
    if (n > max) return mp__seterr(err, MP_ETOOLARGE, "zip: an entry of %zu bytes; the limit is %zu", n, max);
    for (size_t at = 0; at < n; at += CHUNK) {
        int rc = fn(user, (const char *)p + at, n - at < CHUNK ? n - at : CHUNK, err);
        if (rc != MP_OK) return rc;
    }
    return MP_OK;
}

int mp__zip_read(const void *data, size_t len, const mp__zip_entry *e, size_t max,
                 int (*fn)(void *user, const char *chunk, size_t n, mp_error *err), void *user, mp_error *err)
{
    const unsigned char *p = (const unsigned char *)data + e->data;
    if (e->data > len || e->csize > len - e->data) return mp__seterr(err, MP_EMESH, "zip: an entry outside the file");
    if (e->method == 0) return stored(p, e->csize, max, fn, user, err);
    unsigned char *out = malloc(CHUNK);
    z_stream z;
    memset(&z, 0, sizeof z);
    z.zalloc = zalloc, z.zfree = zfree;
    if (!out || inflateInit2(&z, -MAX_WBITS) != Z_OK) {
        free(out);
        return mp__seterr(err, MP_ENOMEM, "out of memory inflating a zip entry");
    }
    int rc = MP_OK, zr = Z_OK;
    size_t total = 0, left = e->csize;
    z.next_in = (unsigned char *)p;
    while (rc == MP_OK && zr != Z_STREAM_END) {
        uInt in = left > (1u << 30) ? 1u << 30 : (uInt)left;
        z.avail_in = in;
        z.next_out = out, z.avail_out = CHUNK;
        zr = inflate(&z, Z_NO_FLUSH);
        left -= in - z.avail_in;
        size_t got = CHUNK - z.avail_out;
        if (zr == Z_MEM_ERROR) rc = mp__seterr(err, MP_ENOMEM, "out of memory inflating a zip entry");
        else if (zr != Z_OK && zr != Z_STREAM_END && !(zr == Z_BUF_ERROR && got))
            rc = mp__seterr(err, MP_EMESH, "zip: the deflated data is corrupt after %zu bytes (%s)", total,
                            z.msg ? z.msg : "truncated");
        else if (got > max - total)
            rc = mp__seterr(err, MP_ETOOLARGE, "zip: an entry inflates past %zu bytes (the limit)", max);
        else if (got)
            total += got, rc = fn(user, (const char *)out, got, err);
        else if (zr != Z_STREAM_END && left == 0)
            rc = mp__seterr(err, MP_EMESH, "zip: the deflated data ends early, after %zu bytes", total);
    }
    inflateEnd(&z);
    free(out);
    return rc;
}
