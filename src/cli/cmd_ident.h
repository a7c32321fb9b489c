/* src/cli/cmd_ident.h -- `symdyn base` and `symdyn identify` (cmd_ident.c).
 * Each takes main()'s argc/argv (argv[1] is the command) and returns the
 * exit status. */
#ifndef SYMDYN_CLI_CMD_IDENT_H
#define SYMDYN_CLI_CMD_IDENT_H
int sd__cli_base(int argc, char **argv);
int sd__cli_identify(int argc, char **argv);
#endif
