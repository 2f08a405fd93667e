/* SPDX-License-Identifier: MIT */
/*
 * file.h - writing a file whole or not at all, for the writers of clips.
 */
#ifndef PRIM_FILE_H
#define PRIM_FILE_H

#include <stdio.h>

#include "prim.h"

/*
 * Writes path by way of path.tmp, renamed into place once written whole, so that a reader
 * never sees half a file and a failed write leaves what was there: write(f, ctx) writes the
 * contents. Returns 0 or PRIM_EIO, err filled with the file, what failed and why.
 */
int prim__file_replace(const char *path, void (*write)(FILE *f, const void *ctx), const void *ctx,
                       struct prim_error *err);

#endif /* PRIM_FILE_H */
