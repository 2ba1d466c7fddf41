// Prints "<type> <LCM_FINGERPRINT>" for every class in package oscnav found in the jar given
// as the first argument (the lcm-spy types jar), by reflection.
import java.util.Enumeration;
import java.util.jar.JarEntry;
import java.util.jar.JarFile;

public class Fingerprints {
  public static void main(String[] args) throws Exception {
    try (JarFile jar = new JarFile(args[0])) {
      for (Enumeration<JarEntry> e = jar.entries(); e.hasMoreElements();) {
        String name = e.nextElement().getName();
        if (!name.startsWith("oscnav/") || !name.endsWith(".class")) continue;
        String cls = name.substring(0, name.length() - 6).replace('/', '.');
        long fp = Class.forName(cls).getField("LCM_FINGERPRINT").getLong(null);
        System.out.println(cls.substring("oscnav.".length()) + " " + fp);
      }
    }
  }
}
