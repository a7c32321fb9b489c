/*
 * src/import/xml.h -- a small, hardened, non-validating XML reader.
 *
 * Internal to symdyn (the URDF importer and the tests use it).  It reads a
 * whole document into arrays of elements and attributes; text content is
 * checked but not kept (URDF carries everything in attributes).
 *
 * What it accepts: elements, attributes in ' or " quotes, the XML
 * declaration and processing instructions (skipped), comments (skipped),
 * CDATA sections inside the root element (skipped), the predefined entities
 * &lt; &gt; &amp; &quot; &apos; and numeric character references (&#65;
 * &#x41;), UTF-8 with an optional byte-order mark.
 *
 * What it refuses, with "path:line:col: error: ..." through
 * sd_ctx_error_at (status SD_EPARSE): DOCTYPE and ENTITY declarations
 * (never expanded: no billion-laughs, no external entities), any other
 * named entity, NUL bytes, more than SD_XML_MAX_SIZE bytes, nesting deeper
 * than SD_XML_MAX_DEPTH, more than SD_XML_MAX_ATTRS attributes on one
 * element, more than SD_XML_MAX_ELEMS elements, duplicate attributes,
 * mismatched or unclosed tags, text or a second element outside the root.
 * Lines are 1-based (LF, CR LF and CR each end a line); columns are 1-based
 * byte offsets within the line (a tab counts as one column).
 *
 * The parser is iterative (no recursion), linear in the input size, and uses
 * the context's allocator only.
 */
#ifndef SD_IMPORT_XML_H
#define SD_IMPORT_XML_H

#include <stddef.h>

#include "symdyn/expr.h"

#define SD_XML_MAX_SIZE ((size_t)16 << 20) /* 16 MiB */
#define SD_XML_MAX_DEPTH 64
#define SD_XML_MAX_ATTRS 64
#define SD_XML_MAX_ELEMS ((size_t)1 << 18)
#define SD_XML_NONE ((size_t)-1)

typedef struct sd__xml_attr {
    const char *name;
    const char *value;  /* entities decoded, NUL-terminated */
    size_t value_len;
    int line, col;      /* of the attribute name */
    int vline, vcol;    /* of the first character of the value */
    size_t name_off_, value_off_; /* pool offsets (internal) */
} sd__xml_attr;

typedef struct sd__xml_elem {
    const char *name;
    int line, col;      /* of the '<' */
    size_t parent;      /* SD_XML_NONE for the root */
    size_t first_child, next_sibling; /* SD_XML_NONE when none */
    size_t attr0, nattrs; /* attributes attr0 .. attr0 + nattrs - 1 */
    size_t name_off_, last_child_; /* internal */
} sd__xml_elem;

typedef struct sd__xml_doc {
    sd_ctx *ctx;
    const char *path;   /* a copy, for messages */
    sd__xml_elem *elems; /* elems[0] is the root element */
    size_t nelems, elems_cap;
    sd__xml_attr *attrs;
    size_t nattrs, attrs_cap;
    char *pool;         /* names, values and the path */
    size_t pool_len, pool_cap;
} sd__xml_doc;

/* Parses text[0..len).  On success returns SD_OK and fills *doc (free it
 * with sd__xml_free).  On error returns the status, the context holds the
 * message, and *doc is empty (sd__xml_free is still allowed). */
sd_status sd__xml_parse(sd_ctx *ctx, const char *path, const char *text, size_t len,
                        sd__xml_doc *doc);
void sd__xml_free(sd__xml_doc *doc);

/* The attribute `name` of element e, or NULL. */
const sd__xml_attr *sd__xml_attr_get(const sd__xml_doc *doc, size_t e, const char *name);
/* The first child of e named `name` (any name if NULL), or SD_XML_NONE. */
size_t sd__xml_child(const sd__xml_doc *doc, size_t e, const char *name);
/* The next sibling of e named `name` (any name if NULL), or SD_XML_NONE. */
size_t sd__xml_next(const sd__xml_doc *doc, size_t e, const char *name);

#endif
