/*
 * Error codes of the firmware core. Negative, like hal_status_t, and below its range (-1..-4) so that
 * a caller can tell a firmware error from a HAL error that the firmware passed on.
 */
#ifndef FW_ERROR_H
#define FW_ERROR_H

#define FW_OK 0
#define FW_ERR_ARG (-16)              /* argument out of range (e.g. a scan count of 0) */
#define FW_ERR_BUFFER_TOO_SMALL (-17) /* the caller's output buffer cannot hold the result */
#define FW_ERR_HAL_STATUS (-18)       /* the HAL returned a status this firmware does not know */
#define FW_ERR_TABLE (-19)            /* a thermal table is malformed (count, order, non-finite entry) */

/* NVM image (fw_nvm.h): each corruption has its own code, so that the status stream can tell them apart. */
#define FW_ERR_NVM_BLANK (-32)     /* header bytes all 0xFF or all 0x00: nothing was ever written */
#define FW_ERR_NVM_MAGIC (-33)     /* the magic is not "IMUC" */
#define FW_ERR_NVM_VERSION (-34)   /* a format version this firmware does not know */
#define FW_ERR_NVM_LENGTH (-35)    /* the payload length is not the one of that format version */
#define FW_ERR_NVM_TRUNCATED (-36) /* the buffer is shorter than the image its header announces */
#define FW_ERR_NVM_CRC (-37)       /* CRC-32 mismatch over header and payload */
#define FW_ERR_NVM_CONTENT (-38)   /* CRC good but a value is unusable (NaN, thermal table malformed) */

#endif /* FW_ERROR_H */
