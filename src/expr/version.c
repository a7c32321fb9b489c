/* version.c -- the library's version, so that a program can check at run
 * time that the header it was compiled against matches the library it runs
 * with (as sqlite3_libversion_number). */
#include "symdyn/version.h"

int sd_version(void)
{
    return SD_VERSION_NUMBER;
}

const char *sd_version_string(void)
{
    return SD_VERSION_STRING;
}
