/* fc_status: names of the status codes. */
#include "fc_status.h"

static const char *const status_names[] = {
#define FC_STATUS_NAME(name, field) #name,
    FC_STATUS_LIST(FC_STATUS_NAME)
#undef FC_STATUS_NAME
};

static const char *const status_fields[] = {
#define FC_STATUS_FIELD(name, field) field,
    FC_STATUS_LIST(FC_STATUS_FIELD)
#undef FC_STATUS_FIELD
};

const char *fc_status_name(fc_status s)
{
    if ((unsigned)s >= (unsigned)FC_STATUS_COUNT) {
        return "FC_STATUS_UNKNOWN";
    }
    return status_names[s];
}

const char *fc_status_field(fc_status s)
{
    if ((unsigned)s >= (unsigned)FC_STATUS_COUNT) {
        return "";
    }
    return status_fields[s];
}
