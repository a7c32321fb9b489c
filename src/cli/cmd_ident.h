/* src/cli/cmd_ident.h -- `symdyn base` and `symdyn identify` (cmd_ident.c).
 * Each takes the parsed command line and returns the exit status. */
#ifndef SYMDYN_CLI_CMD_IDENT_H
#define SYMDYN_CLI_CMD_IDENT_H
#include "cli.h"
int sd__cli_base(const cli_args *a);
int sd__cli_identify(const cli_args *a);
/* `text/latex --frames A,B`: appends the frames' kinematics to out (for
 * LaTeX inside a standalone document's body). */
#include "symdyn/symdyn.h"
sd_status sd__cli_frames(sd_model *m, const char *names, int latex, sd_buf *out);
/* `text/latex --base`: appends the standard and base parameters as
 * `symdyn base [--latex]` prints them. */
sd_status sd__cli_base_emit(sd_model *m, int latex, sd_buf *out);
/* `info`: the "frames (N):" list. */
void sd__cli_info_frames(const sd_model *m, sd_buf *b);
#endif
