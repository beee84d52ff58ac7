/* One call per decode for the bench: asn1c's UPER decode of a complete CAM or CPM v1 into
 * its own structures, then their release (v2xgw's and c-its-parser's rows drop their values
 * too). Returns 1 when asn1c decoded the bytes. */
#include <stddef.h>
#include <stdint.h>

#include "CAM.h"
#include "CPM.h"
#include "per_decoder.h"

static int decode_and_free(asn_TYPE_descriptor_t *type, const uint8_t *bytes, size_t len) {
    void *value = 0;
    asn_dec_rval_t result = uper_decode_complete(0, type, &value, bytes, len);
    int decoded = result.code == RC_OK;
    ASN_STRUCT_FREE(*type, value);
    return decoded;
}

int v2xgw_asn1c_decode_cam(const uint8_t *bytes, size_t len) {
    return decode_and_free(&asn_DEF_CAM, bytes, len);
}

int v2xgw_asn1c_decode_cpm(const uint8_t *bytes, size_t len) {
    return decode_and_free(&asn_DEF_CPM, bytes, len);
}
