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
    /* glibc defines CMPLX for GCC only; a complex value is laid out as an
     * array of its two parts (C11 6.2.5), which keeps a NaN or -0 part
     * exact, as CMPLX does (re + im*I would not) */
    st_complex z;
    double *p = (double *)&z;
    p[0] = re;
    p[1] = im;
    return z;
#endif
}
