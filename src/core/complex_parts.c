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
#ifdef CMPLX
    return CMPLX(re, im);
#else
    /* glibc's <complex.h> gives clang no CMPLX; re + im·I would turn an
     * infinite part into NaN.  C11 lays a complex out as double[2]. */
    st_complex z;
    ((double *)&z)[0] = re;
    ((double *)&z)[1] = im;
    return z;
#endif
}
