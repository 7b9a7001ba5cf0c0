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

#endif /* FW_ERROR_H */
