/* LD_PRELOAD shim: a bind() to the wildcard address binds loopback instead, when the ROS environment is
 * loopback-only.
 *
 * Why: roscpp binds its TCPROS port to 127.0.0.1 when ROS_IP is 127.* (Transport::only_localhost_allowed_), but
 * its XML-RPC port goes through xmlrpcpp's XmlRpcSocket::bind, which always binds INADDR_ANY / in6addr_any. With
 * this library preloaded (scripts/env.sh does), xmlrpcpp follows the same rule as TCPROS, so a C++ node (rosout,
 * robot_state_publisher) listens on loopback only.
 *
 * The rule, read once when the library loads: ROS_IP or ROS_HOSTNAME is 127.*, ::1 or localhost. Otherwise (a
 * real cell: ROS_IP set to a real interface) every bind() passes through unchanged. No ROS in here.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <netinet/in.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>

typedef int (*bind_fn)(int, const struct sockaddr *, socklen_t);

static bind_fn real_bind;
static int loopback_only;

static int names_loopback(const char *value)
{
  return value != NULL &&
         (strncmp(value, "127.", 4) == 0 || strcmp(value, "::1") == 0 || strcmp(value, "localhost") == 0);
}

__attribute__((constructor)) static void read_environment(void)
{
  real_bind = (bind_fn)dlsym(RTLD_NEXT, "bind");
  loopback_only = names_loopback(getenv("ROS_IP")) || names_loopback(getenv("ROS_HOSTNAME"));
}

int bind(int fd, const struct sockaddr *address, socklen_t length)
{
  if (real_bind == NULL)
  {
    errno = ENOSYS;
    return -1;
  }
  if (loopback_only && address != NULL)
  {
    if (address->sa_family == AF_INET && length >= sizeof(struct sockaddr_in))
    {
      struct sockaddr_in in4;
      memcpy(&in4, address, sizeof in4);
      if (in4.sin_addr.s_addr == htonl(INADDR_ANY))
      {
        in4.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        return real_bind(fd, (const struct sockaddr *)&in4, sizeof in4);
      }
    }
    else if (address->sa_family == AF_INET6 && length >= sizeof(struct sockaddr_in6))
    {
      struct sockaddr_in6 in6;
      memcpy(&in6, address, sizeof in6);
      if (IN6_IS_ADDR_UNSPECIFIED(&in6.sin6_addr))
      {
        in6.sin6_addr = in6addr_loopback;
        return real_bind(fd, (const struct sockaddr *)&in6, sizeof in6);
      }
    }
  }
  return real_bind(fd, address, length);
}
