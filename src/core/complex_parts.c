/* src/core/complex_parts.c — st_complex for callers without C99 complex
 * arithmetic (C++ compilers other than GCC/clang, FFI layers that pass
 * only doubles): the parts of a value and a value from its parts. */
#include "slabtrack.h"

double st_complex_real(st_complex z)
{
    return creal(z);
}

double st_complex_imag(st_complex z)
{
    return cimag(z);
}

st_complex st_complex_make(double re, double im)
{
    return CMPLX(re, im);
}
