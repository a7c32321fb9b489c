/* symdyn/version.h -- version of the headers; sd_version() is the library's.
 * The three numbers below are the only place the version is written: the
 * string is made from them and CMakeLists.txt reads them for project(), the
 * shared library's SOVERSION, symdyn.pc and symdynConfigVersion.cmake. */
#ifndef SYMDYN_VERSION_H
#define SYMDYN_VERSION_H

#include "symdyn/expr.h"

#define SD_VERSION_MAJOR 0
#define SD_VERSION_MINOR 2
#define SD_VERSION_PATCH 0
#define SD__VERSION_STR(x) #x
#define SD__VERSION_XSTR(x) SD__VERSION_STR(x)
#define SD_VERSION_STRING                                                              \
    SD__VERSION_XSTR(SD_VERSION_MAJOR) "." SD__VERSION_XSTR(SD_VERSION_MINOR) "."      \
    SD__VERSION_XSTR(SD_VERSION_PATCH)
/* major*10000 + minor*100 + patch, as SQLITE_VERSION_NUMBER */
#define SD_VERSION_NUMBER (SD_VERSION_MAJOR * 10000 + SD_VERSION_MINOR * 100 + SD_VERSION_PATCH)

#ifdef __cplusplus
extern "C" {
#endif
/* The library's SD_VERSION_NUMBER, to check that header and library match. */
SD_API int sd_version(void);
SD_API const char *sd_version_string(void);
#ifdef __cplusplus
}
#endif

#endif
