// Must NOT link: the image's heap guard. mps2.ld has no heap and no `end` symbol and no syscall
// library is linked, so newlib's malloc finds no _sbrk. scripts/cross_check.sh builds this target
// and requires the link to fail on exactly that (a guard that could not fail proves nothing).
#include <cstdlib>

int main() {
  void* volatile p = std::malloc(16);
  std::free(p);
  return 0;
}
