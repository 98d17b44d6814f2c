// The resources themselves are compiled in by qt_add_resources; this translation unit only
// gives the library a body.
namespace riasmc {
int resourcesLinked()
{
    return 1;
}
} // namespace riasmc
