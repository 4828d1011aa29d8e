/* include/slabtrack_end.h — closes what slabtrack_begin.h opened. */
#ifdef __cplusplus
}
#undef complex
#endif
#if defined(__GNUC__)
#pragma GCC visibility pop
#endif
