/* The recorded test vector, the host reference and (tape image) the host's libm tape,
 * linked into the image as they are (tests/target/fcvec.h, libm_tape.h; FCVEC_IN,
 * FCVEC_REF, FCVEC_TAPE name the files, see firmware/arm.mk). */
    .syntax unified

    .section .fcvec_in, "a", %progbits
    .balign 4
    .global fcvec_in_start, fcvec_in_end
fcvec_in_start:
    .incbin FCVEC_IN
fcvec_in_end:

    .section .fcvec_ref, "a", %progbits
    .balign 4
    .global fcvec_ref_start, fcvec_ref_end
fcvec_ref_start:
    .incbin FCVEC_REF
fcvec_ref_end:

#ifdef FCVEC_TAPE
    .section .fcvec_ref, "a", %progbits
    .balign 4
    .global fcvec_tape_start, fcvec_tape_end
fcvec_tape_start:
    .incbin FCVEC_TAPE
fcvec_tape_end:
#endif
