/* cmd_teach.h -- the teaching commands of the CLI (cmd_teach.c). */
#ifndef SYMDYN_CLI_CMD_TEACH_H
#define SYMDYN_CLI_CMD_TEACH_H

#include "symdyn/symdyn.h"

/* `symdyn verify MODEL HAND`: appends the report to out.  Returns 0 when
 * every entry of HAND agrees, 1 when some do not or HAND cannot be read
 * (the message is then printed to stderr), -1 on an error of the context. */
int sd_cli_verify(sd_dynamics *d, const char *hand_path, sd_buf *out);

#endif
