/*
 * src/import/xml.c -- the hardened XML reader of xml.h.
 *
 * One forward pass over the bytes with an explicit stack of open elements:
 * no recursion, every loop advances the position, so any input ends in
 * linear time with either a document or one positioned error.
 */
#include "import/xml.h"

#include "expr/diag.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

typedef struct xp {
    sd_ctx *ctx;
    sd__xml_doc *doc;
    const char *path;
    const char *s;
    size_t len, pos;
    int line, col;
    size_t stack[SD_XML_MAX_DEPTH];
    size_t depth;
} xp;

/* Errors name input fragments; keep them short and printable. */
static void show(char *out, size_t cap, const char *s, size_t n)
{
    size_t i, o = 0;
    for (i = 0; i < n && o + 5 < cap; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c >= 0x20 && c < 0x7f) out[o++] = (char)c;
        else { snprintf(out + o, cap - o, "\\x%02x", c); o += 4; }
    }
    if (i < n && o + 4 <= cap) { memcpy(out + o, "...", 3); o += 3; }
    out[o] = 0;
}

static sd_status xerr(xp *p, int line, int col, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static sd_status xerr(xp *p, int line, int col, const char *fmt, ...)
{
    va_list ap;
    sd_status st;
    va_start(ap, fmt);
    st = sd__verror_at_path(p->ctx, SD_EPARSE, p->path, line, col, fmt, ap);
    va_end(ap);
    return st;
}

/* ------------------------------------------------------------------------ */
/* position                                                                  */

static int at_end(const xp *p) { return p->pos >= p->len; }
static int cur(const xp *p) { return p->pos < p->len ? (unsigned char)p->s[p->pos] : -1; }
static int peek(const xp *p, size_t k)
{
    return p->pos + k < p->len ? (unsigned char)p->s[p->pos + k] : -1;
}
static int starts(const xp *p, const char *lit)
{
    size_t n = strlen(lit);
    return p->len - p->pos >= n && memcmp(p->s + p->pos, lit, n) == 0;
}

/* Advances one byte, keeping line and column.  CR LF is one line end. */
static void adv(xp *p)
{
    char c = p->s[p->pos++];
    if (c == '\n') {
        if (!(p->pos >= 2 && p->s[p->pos - 2] == '\r')) p->line++;
        p->col = 1;
    } else if (c == '\r') {
        p->line++;
        p->col = 1;
    } else {
        p->col++;
    }
}

static void advn(xp *p, size_t n)
{
    while (n-- > 0 && !at_end(p)) adv(p);
}

static int is_ws(int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
static int name_start(int c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' ||
           c >= 0x80;
}
static int name_char(int c)
{
    return name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}
static void skip_ws(xp *p)
{
    while (is_ws(cur(p))) adv(p);
}

/* ------------------------------------------------------------------------ */
/* storage                                                                   */

static int grow(sd_ctx *ctx, void **arr, size_t *cap, size_t need, size_t elem)
{
    size_t ncap;
    void *n;
    if (need <= *cap) return 1;
    ncap = *cap ? *cap : 16;
    while (ncap < need) ncap *= 2;
    n = sd_ctx_realloc(ctx, *arr, *cap * elem, ncap * elem);
    if (!n) return 0;
    *arr = n;
    *cap = ncap;
    return 1;
}

static int pool_put(xp *p, const char *s, size_t n, size_t *off)
{
    sd__xml_doc *d = p->doc;
    if (!grow(p->ctx, (void **)&d->pool, &d->pool_cap, d->pool_len + n + 1, 1)) return 0;
    memcpy(d->pool + d->pool_len, s, n);
    d->pool[d->pool_len + n] = 0;
    *off = d->pool_len;
    d->pool_len += n + 1;
    return 1;
}

static int pool_putc(xp *p, char c)
{
    sd__xml_doc *d = p->doc;
    if (!grow(p->ctx, (void **)&d->pool, &d->pool_cap, d->pool_len + 1, 1)) return 0;
    d->pool[d->pool_len++] = c;
    return 1;
}

/* ------------------------------------------------------------------------ */
/* lexical pieces                                                            */

/* Reads a name at the current position; 0 with an error if there is none. */
static int read_name(xp *p, const char *what, size_t *start, size_t *n)
{
    if (!name_start(cur(p))) {
        char buf[16];
        if (at_end(p)) return xerr(p, p->line, p->col, "unexpected end of file, expected %s", what), 0;
        show(buf, sizeof buf, p->s + p->pos, 1);
        return xerr(p, p->line, p->col, "expected %s, found '%s'", what, buf), 0;
    }
    *start = p->pos;
    while (name_char(cur(p))) adv(p);
    *n = p->pos - *start;
    return 1;
}

static int put_utf8(xp *p, uint32_t cp)
{
    char b[4];
    size_t n;
    if (cp < 0x80) { b[0] = (char)cp; n = 1; }
    else if (cp < 0x800) { b[0] = (char)(0xC0 | (cp >> 6)); b[1] = (char)(0x80 | (cp & 0x3F)); n = 2; }
    else if (cp < 0x10000) {
        b[0] = (char)(0xE0 | (cp >> 12)); b[1] = (char)(0x80 | ((cp >> 6) & 0x3F));
        b[2] = (char)(0x80 | (cp & 0x3F)); n = 3;
    } else {
        b[0] = (char)(0xF0 | (cp >> 18)); b[1] = (char)(0x80 | ((cp >> 12) & 0x3F));
        b[2] = (char)(0x80 | ((cp >> 6) & 0x3F)); b[3] = (char)(0x80 | (cp & 0x3F)); n = 4;
    }
    for (size_t i = 0; i < n; i++)
        if (!pool_putc(p, b[i])) return 0;
    return 1;
}

/* Decodes the reference at '&'; appends it to the pool when `keep`.  Only
 * the five predefined entities and character references exist here: a
 * document cannot declare entities, so nothing is ever expanded. */
static int read_ref(xp *p, int keep)
{
    int line = p->line, col = p->col;
    size_t start = p->pos, n = 0;
    char buf[48];
    while (p->pos + n < p->len && n < 16 && p->s[p->pos + n] != ';' && p->s[p->pos + n] != '<' &&
           p->s[p->pos + n] != '"' && p->s[p->pos + n] != '\'' && !is_ws((unsigned char)p->s[p->pos + n]))
        n++;
    if (p->pos + n >= p->len || p->s[p->pos + n] != ';') {
        show(buf, sizeof buf, p->s + start, n ? n : 1);
        return xerr(p, line, col, "unterminated entity reference '%s' (a literal & is written &amp;)", buf), 0;
    }
    n++; /* include ';' */
    if (n >= 3 && p->s[start + 1] == '#') {
        uint32_t cp = 0;
        size_t i = start + 2, end = start + n - 1;
        int hex = 0, ok = i < end;
        if (i < end && p->s[i] == 'x') { hex = 1; i++; ok = i < end; }
        for (; ok && i < end; i++) {
            int c = (unsigned char)p->s[i], v;
            if (c >= '0' && c <= '9') v = c - '0';
            else if (hex && c >= 'a' && c <= 'f') v = c - 'a' + 10;
            else if (hex && c >= 'A' && c <= 'F') v = c - 'A' + 10;
            else { ok = 0; break; }
            cp = cp * (hex ? 16u : 10u) + (uint32_t)v;
            if (cp > 0x10FFFF) { ok = 0; break; }
        }
        if (!ok || cp == 0 || (cp >= 0xD800 && cp <= 0xDFFF)) {
            show(buf, sizeof buf, p->s + start, n);
            return xerr(p, line, col, "invalid character reference '%s'", buf), 0;
        }
        advn(p, n);
        return keep ? put_utf8(p, cp) : 1;
    } else {
        static const char *const names[5] = {"&lt;", "&gt;", "&amp;", "&quot;", "&apos;"};
        static const char chars[5] = {'<', '>', '&', '"', '\''};
        for (int k = 0; k < 5; k++) {
            if (strlen(names[k]) == n && memcmp(p->s + start, names[k], n) == 0) {
                advn(p, n);
                return keep ? pool_putc(p, chars[k]) : 1;
            }
        }
        show(buf, sizeof buf, p->s + start, n);
        return xerr(p, line, col, "unknown entity '%s' (only &lt; &gt; &amp; &quot; &apos; and &#...; are allowed)", buf), 0;
    }
}

/* Skips up to and including `close`; 0 with an error naming `what` (opened at
 * line:col) if the input ends first. */
static int skip_until(xp *p, const char *close, const char *what, int line, int col)
{
    while (!at_end(p)) {
        if (starts(p, close)) { advn(p, strlen(close)); return 1; }
        if (p->s[p->pos] == 0) return xerr(p, p->line, p->col, "NUL byte in input"), 0;
        adv(p);
    }
    return xerr(p, line, col, "unterminated %s", what), 0;
}

/* ------------------------------------------------------------------------ */
/* elements                                                                  */

static int start_tag(xp *p)
{
    sd__xml_doc *d = p->doc;
    int line = p->line, col = p->col;
    size_t nstart, nlen, e, parent;
    sd__xml_elem *el;

    if (p->depth == 0 && d->nelems > 0)
        return xerr(p, line, col, "content after the root element"), 0;
    if (p->depth >= SD_XML_MAX_DEPTH)
        return xerr(p, line, col, "elements nested deeper than %d", SD_XML_MAX_DEPTH), 0;
    if (d->nelems >= SD_XML_MAX_ELEMS)
        return xerr(p, line, col, "more than %zu elements", (size_t)SD_XML_MAX_ELEMS), 0;
    adv(p); /* '<' */
    if (!read_name(p, "an element name", &nstart, &nlen)) return 0;
    if (!grow(p->ctx, (void **)&d->elems, &d->elems_cap, d->nelems + 1, sizeof *d->elems)) return 0;
    e = d->nelems++;
    el = &d->elems[e];
    memset(el, 0, sizeof *el);
    el->line = line;
    el->col = col;
    el->first_child = el->next_sibling = el->last_child_ = SD_XML_NONE;
    el->attr0 = d->nattrs;
    parent = p->depth ? p->stack[p->depth - 1] : SD_XML_NONE;
    el->parent = parent;
    if (!pool_put(p, p->s + nstart, nlen, &el->name_off_)) return 0;
    if (parent != SD_XML_NONE) {
        sd__xml_elem *pe = &d->elems[parent];
        if (pe->last_child_ == SD_XML_NONE) pe->first_child = e;
        else d->elems[pe->last_child_].next_sibling = e;
        pe->last_child_ = e;
    }

    for (;;) {
        int had_ws = is_ws(cur(p));
        size_t astart, alen, a;
        int aline, acol, q;
        sd__xml_attr *at;
        skip_ws(p);
        if (at_end(p)) return xerr(p, line, col, "unterminated start tag"), 0;
        if (cur(p) == '/' ) {
            if (peek(p, 1) != '>') return xerr(p, p->line, p->col, "expected '>' after '/'"), 0;
            advn(p, 2);
            return 1; /* empty element: not pushed */
        }
        if (cur(p) == '>') {
            adv(p);
            p->stack[p->depth++] = e;
            return 1;
        }
        if (!had_ws) return xerr(p, p->line, p->col, "expected whitespace, '>' or '/>'"), 0;
        aline = p->line;
        acol = p->col;
        if (!read_name(p, "an attribute name", &astart, &alen)) return 0;
        if (d->elems[e].nattrs >= SD_XML_MAX_ATTRS)
            return xerr(p, aline, acol, "more than %d attributes on one element", SD_XML_MAX_ATTRS), 0;
        for (size_t k = d->elems[e].attr0; k < d->nattrs; k++) {
            const char *other = d->pool + d->attrs[k].name_off_;
            if (strlen(other) == alen && memcmp(other, p->s + astart, alen) == 0) {
                char buf[80];
                show(buf, sizeof buf, other, alen);
                return xerr(p, aline, acol, "duplicate attribute '%s'", buf), 0;
            }
        }
        skip_ws(p);
        if (cur(p) != '=') return xerr(p, p->line, p->col, "expected '=' after the attribute name"), 0;
        adv(p);
        skip_ws(p);
        q = cur(p);
        if (q != '"' && q != '\'')
            return xerr(p, p->line, p->col, "expected a quoted attribute value"), 0;
        adv(p);
        if (!grow(p->ctx, (void **)&d->attrs, &d->attrs_cap, d->nattrs + 1, sizeof *d->attrs)) return 0;
        a = d->nattrs++;
        d->elems[e].nattrs++;
        at = &d->attrs[a];
        memset(at, 0, sizeof *at);
        at->line = aline;
        at->col = acol;
        at->vline = p->line;
        at->vcol = p->col;
        if (!pool_put(p, p->s + astart, alen, &at->name_off_)) return 0;
        d->attrs[a].value_off_ = d->pool_len;
        for (;;) {
            int c = cur(p);
            if (c < 0) return xerr(p, d->attrs[a].vline, d->attrs[a].vcol - 1, "unterminated attribute value"), 0;
            if (c == q) { adv(p); break; }
            if (c == 0) return xerr(p, p->line, p->col, "NUL byte in input"), 0;
            if (c == '<') return xerr(p, p->line, p->col, "'<' in an attribute value (write &lt;)"), 0;
            if (c == '&') {
                if (!read_ref(p, 1)) return 0;
                continue;
            }
            /* attribute-value normalisation: literal white space is a space */
            if (!pool_putc(p, is_ws(c) ? ' ' : (char)c)) return 0;
            adv(p);
        }
        if (!pool_putc(p, 0)) return 0;
        d->attrs[a].value_len = d->pool_len - 1 - d->attrs[a].value_off_;
    }
}

static int end_tag(xp *p)
{
    sd__xml_doc *d = p->doc;
    int line = p->line, col = p->col;
    size_t nstart, nlen, top;
    const char *want;
    char buf[80], buf2[80];
    advn(p, 2); /* "</" */
    if (!read_name(p, "an element name", &nstart, &nlen)) return 0;
    skip_ws(p);
    if (cur(p) != '>') return xerr(p, p->line, p->col, "expected '>' to end the closing tag"), 0;
    adv(p);
    show(buf, sizeof buf, p->s + nstart, nlen);
    if (p->depth == 0) return xerr(p, line, col, "closing tag </%s> without an open element", buf), 0;
    top = p->stack[p->depth - 1];
    want = d->pool + d->elems[top].name_off_;
    if (strlen(want) != nlen || memcmp(want, p->s + nstart, nlen) != 0) {
        show(buf2, sizeof buf2, want, strlen(want));
        return xerr(p, line, col, "closing tag </%s> does not match <%s> opened at %d:%d", buf,
                    buf2, d->elems[top].line, d->elems[top].col), 0;
    }
    p->depth--;
    return 1;
}

static int parse_all(xp *p)
{
    sd__xml_doc *d = p->doc;
    if (p->len > SD_XML_MAX_SIZE)
        return xerr(p, 1, 1, "input larger than %zu bytes", (size_t)SD_XML_MAX_SIZE), 0;
    if (starts(p, "\xEF\xBB\xBF")) { p->pos = 3; } /* BOM: not a column */
    while (!at_end(p)) {
        int c = cur(p);
        int line = p->line, col = p->col;
        if (c == '<') {
            if (starts(p, "<?")) {
                advn(p, 2);
                if (!skip_until(p, "?>", "processing instruction", line, col)) return 0;
            } else if (starts(p, "<!--")) {
                advn(p, 4);
                if (!skip_until(p, "-->", "comment", line, col)) return 0;
            } else if (starts(p, "<![CDATA[")) {
                if (p->depth == 0) return xerr(p, line, col, "CDATA section outside the root element"), 0;
                advn(p, 9);
                if (!skip_until(p, "]]>", "CDATA section", line, col)) return 0;
            } else if (starts(p, "<!DOCTYPE") || starts(p, "<!ENTITY")) {
                return xerr(p, line, col, "DOCTYPE and ENTITY declarations are not supported"), 0;
            } else if (starts(p, "<!")) {
                return xerr(p, line, col, "unsupported markup declaration '<!'"), 0;
            } else if (starts(p, "</")) {
                if (!end_tag(p)) return 0;
            } else {
                if (!start_tag(p)) return 0;
            }
        } else if (c == 0) {
            return xerr(p, line, col, "NUL byte in input"), 0;
        } else if (p->depth == 0) {
            if (!is_ws(c)) {
                return xerr(p, line, col, d->nelems ? "text after the root element"
                                                    : "text before the root element"), 0;
            }
            adv(p);
        } else if (c == '&') {
            if (!read_ref(p, 0)) return 0;
        } else {
            adv(p);
        }
    }
    if (p->depth > 0) {
        const sd__xml_elem *el = &d->elems[p->stack[p->depth - 1]];
        char buf[80];
        const char *nm = d->pool + el->name_off_;
        show(buf, sizeof buf, nm, strlen(nm));
        return xerr(p, p->line, p->col, "end of file inside <%s> opened at %d:%d", buf, el->line,
                    el->col), 0;
    }
    if (d->nelems == 0) return xerr(p, p->line, p->col, "no root element"), 0;
    return 1;
}

sd_status sd__xml_parse(sd_ctx *ctx, const char *path, const char *text, size_t len,
                        sd__xml_doc *doc)
{
    xp p;
    size_t path_off = 0;
    memset(doc, 0, sizeof *doc);
    doc->ctx = ctx;
    memset(&p, 0, sizeof p);
    p.ctx = ctx;
    p.doc = doc;
    p.path = path ? path : "-";
    p.s = text ? text : "";
    p.len = text ? len : 0;
    p.line = p.col = 1;
    if (!parse_all(&p) || !pool_put(&p, p.path, strlen(p.path), &path_off)) {
        sd_status st = sd_ctx_status(ctx);
        sd__xml_free(doc);
        doc->ctx = ctx;
        return st != SD_OK ? st : SD_ENOMEM;
    }
    /* the pool no longer moves: turn offsets into pointers */
    for (size_t i = 0; i < doc->nelems; i++) doc->elems[i].name = doc->pool + doc->elems[i].name_off_;
    for (size_t i = 0; i < doc->nattrs; i++) {
        doc->attrs[i].name = doc->pool + doc->attrs[i].name_off_;
        doc->attrs[i].value = doc->pool + doc->attrs[i].value_off_;
    }
    doc->path = doc->pool + path_off;
    return SD_OK;
}

void sd__xml_free(sd__xml_doc *doc)
{
    if (!doc || !doc->ctx) return;
    sd_ctx_dealloc(doc->ctx, doc->elems, doc->elems_cap * sizeof *doc->elems);
    sd_ctx_dealloc(doc->ctx, doc->attrs, doc->attrs_cap * sizeof *doc->attrs);
    sd_ctx_dealloc(doc->ctx, doc->pool, doc->pool_cap);
    memset(doc, 0, sizeof *doc);
}

const sd__xml_attr *sd__xml_attr_get(const sd__xml_doc *doc, size_t e, const char *name)
{
    if (e >= doc->nelems) return NULL;
    for (size_t i = 0; i < doc->elems[e].nattrs; i++) {
        const sd__xml_attr *a = &doc->attrs[doc->elems[e].attr0 + i];
        if (strcmp(a->name, name) == 0) return a;
    }
    return NULL;
}

size_t sd__xml_child(const sd__xml_doc *doc, size_t e, const char *name)
{
    size_t c;
    if (e >= doc->nelems) return SD_XML_NONE;
    for (c = doc->elems[e].first_child; c != SD_XML_NONE; c = doc->elems[c].next_sibling)
        if (!name || strcmp(doc->elems[c].name, name) == 0) return c;
    return SD_XML_NONE;
}

size_t sd__xml_next(const sd__xml_doc *doc, size_t e, const char *name)
{
    size_t c;
    if (e >= doc->nelems) return SD_XML_NONE;
    for (c = doc->elems[e].next_sibling; c != SD_XML_NONE; c = doc->elems[c].next_sibling)
        if (!name || strcmp(doc->elems[c].name, name) == 0) return c;
    return SD_XML_NONE;
}
