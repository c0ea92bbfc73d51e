/* commands.h — the subcommands of `ecodrive`; one function each, argv[0] = the name. */
#ifndef ED_COMMANDS_H
#define ED_COMMANDS_H

int cmd_run(int argc, char **argv);

#endif
