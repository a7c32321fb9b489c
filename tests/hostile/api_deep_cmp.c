/* tests/hostile/api_deep_cmp.c -- reproducer (not a test): sd_expr_cmp
 * recurses without a depth bound.  Two similar chains sin(...sin(x + x)...)
 * and sin(...sin(x + y)...) nested 10^6 deep are built through the C API;
 * adding them sorts the terms with sd_expr_cmp, which overflows the stack.
 *   cc -Iinclude tests/hostile/api_deep_cmp.c build/libsymdyn.a -lm && ./a.out
 * Was: SIGSEGV (stack overflow).  Fixed: sd_expr_cmp is a loop; prints "ok".
 * test_hostile (api_deep_nesting) runs the same under a 256 KiB stack. */
#include <stdio.h>

#include "symdyn/symdyn.h"

int main(void)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(ctx, "x"), *y = sd_expr_sym(ctx, "y");
    sd_expr *e = x, *f = x;
    for (int i = 0; i < 1000000; i++) {
        e = sd_expr_sin(ctx, sd_expr_add(ctx, e, x));
        f = sd_expr_sin(ctx, sd_expr_add(ctx, f, y));
    }
    sd_expr *s = sd_expr_add(ctx, e, f);
    printf("%s: %s\n", s ? "ok" : "error", sd_ctx_errmsg(ctx));
    sd_ctx_free(ctx);
    return 0;
}
