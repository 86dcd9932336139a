#include "demorph/error.h"

#include <stdio.h>
#include <string.h>

/* One message per process is enough: the CLI is single-threaded and every
 * error path returns straight up to main. */
static char dm_msg[4096];

dm_status dm_error_set(dm_status code, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(dm_msg, sizeof dm_msg, fmt, ap);
  va_end(ap);
  return code;
}

dm_status dm_error_prefix(dm_status code, const char *fmt, ...)
{
  char head[1024], old[sizeof dm_msg - sizeof head];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(head, sizeof head, fmt, ap);
  va_end(ap);
  memcpy(old, dm_msg, sizeof old - 1);
  old[sizeof old - 1] = 0;
  snprintf(dm_msg, sizeof dm_msg, "%s%s", head, old);
  return code;
}

const char *dm_error_message(void)
{
  return dm_msg;
}

void dm_error_clear(void)
{
  dm_msg[0] = '\0';
}
