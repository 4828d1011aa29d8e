/* include/slabtrack_begin.h — opens the declarations of a public header of
 * slabtrack (closed by slabtrack_end.h; the pair as SDL's begin_code.h /
 * close_code.h).  Every header in include/ wraps its declarations in it,
 * after its own #includes:
 *  - symbol visibility: the library is built with -fvisibility=hidden and
 *    exports exactly what its public headers declare (GCC/clang pragma), so
 *    a function added to a public header is exported without any mark;
 *  - C linkage for C++ callers;
 *  - C++: `double complex` in the declarations reads as the C99 type
 *    `double _Complex` (a GCC/clang extension in C++, the same ABI), the
 *    macro lives only between begin and end.  See st_complex in slabtrack.h.
 * Not include-guarded on purpose: included once per public header. */
#if defined(__GNUC__)
#pragma GCC visibility push(default)
#endif
#ifdef __cplusplus
#define complex _Complex
extern "C" {
#endif
