// placeholder replaced by the io module
namespace uwb::io {}
