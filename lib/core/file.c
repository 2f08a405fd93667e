/* SPDX-License-Identifier: MIT */
/*
 * file.c - writing a file whole or not at all (see file.h).
 */
#include <errno.h>
#include <string.h>

#include "file.h"
#include "private.h"

int
prim__file_replace(const char *path, void (*write)(FILE *f, const void *ctx), const void *ctx,
                   struct prim_error *err)
{
    char tmp[4096];
    size_t n = strlen(path);
    if (n + sizeof(".tmp") > sizeof(tmp))
        return prim__error(err, PRIM_EIO, path, 0, "cannot create a file: %s",
                           strerror(ENAMETOOLONG));
    memcpy(tmp, path, n);
    memcpy(tmp + n, ".tmp", sizeof(".tmp"));

    FILE *f = fopen(tmp, "wb");
    if (f == NULL)
        return prim__error(err, PRIM_EIO, path, 0, "cannot create %s: %s", tmp, strerror(errno));
    errno = 0;
    write(f, ctx);
    int saved = ferror(f) ? (errno ? errno : EIO) : 0;
    if (fclose(f) != 0 && saved == 0)
        saved = errno ? errno : EIO;
    const char *what = "cannot write";
    if (saved == 0 && rename(tmp, path) != 0) {
        saved = errno;
        what = "cannot rename into place";
    }
    if (saved != 0) {
        int rc = prim__error(err, PRIM_EIO, path, 0, "%s %s: %s", what, tmp, strerror(saved));
        remove(tmp);
        return rc;
    }
    return 0;
}
