// Decodes every event of an LCM log the way lcm-spy does: the class is looked up by fingerprint in
// lcm.spy.LCMTypeDatabase (which scans the class path, as lcm-spy does at start), the object made by
// the class's DataInput constructor, and its utime field read. With the laprob jar on the class path,
// every event on a laprob channel must decode.
//
//   java -cp lcm.jar:laprob_lcmtypes.jar:<dir of this class> LaprobSpyCheck LOG CHANNEL=TYPE...
//
// Prints "CHANNEL TYPE COUNT" per channel; exits 1 when an event does not decode or an expected
// CHANNEL=TYPE (e.g. LAPROB_ROBOT_STATE=laprob.lcmt_robot_state) has no events.

import java.io.ByteArrayInputStream;
import java.io.DataInput;
import java.io.DataInputStream;
import java.io.EOFException;
import java.util.Map;
import java.util.TreeMap;

public class LaprobSpyCheck {
  public static void main(String[] args) throws Exception {
    if (args.length < 1) {
      System.err.println("usage: LaprobSpyCheck LOG CHANNEL=TYPE...");
      System.exit(2);
    }
    lcm.spy.LCMTypeDatabase db = new lcm.spy.LCMTypeDatabase();
    lcm.logging.Log log = new lcm.logging.Log(args[0], "r");
    Map<String, Integer> counts = new TreeMap<>();
    int failures = 0;
    while (true) {
      lcm.logging.Log.Event ev;
      try {
        ev = log.readNext();
      } catch (EOFException e) {
        break;
      }
      if (ev.data.length < 8) {
        System.out.println("short event on " + ev.channel);
        failures++;
        continue;
      }
      long fingerprint = new DataInputStream(new ByteArrayInputStream(ev.data)).readLong();
      Class<?> cls = db.getClassByFingerprint(fingerprint);
      if (cls == null) {
        System.out.println("no class for the fingerprint on " + ev.channel);
        failures++;
        continue;
      }
      try {
        Object o = cls.getConstructor(DataInput.class)
                       .newInstance(new DataInputStream(new ByteArrayInputStream(ev.data)));
        long utime = cls.getField("utime").getLong(o);
        if (utime == 0) throw new IllegalStateException("utime is 0");
      } catch (Exception e) {
        System.out.println("cannot decode " + ev.channel + " as " + cls.getName() + ": " + e);
        failures++;
        continue;
      }
      counts.merge(ev.channel + "=" + cls.getName(), 1, Integer::sum);
    }
    log.close();
    for (Map.Entry<String, Integer> e : counts.entrySet()) {
      System.out.println(e.getKey().replace('=', ' ') + " " + e.getValue());
    }
    for (int i = 1; i < args.length; i++) {
      if (!counts.containsKey(args[i])) {
        System.out.println("missing: " + args[i]);
        failures++;
      }
    }
    System.exit(failures == 0 ? 0 : 1);
  }
}
